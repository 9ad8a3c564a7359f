#include "estimate/estimators/dmap_approx.h"

namespace mrloc {

DmapApprox::DmapApprox(DmapApproxOptions options) : impl_((options.Validate(), options), "dmap-approx") {}

}  // namespace mrloc
