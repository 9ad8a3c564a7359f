// MRLOC_CHECK(cond, message-stream): a bug check, always on (also in Release). Throws
// mrloc::InternalError naming the source location, so the CLI can report it and exit 1.
#pragma once

#include <sstream>

#include "estimate/common/error.h"

#define MRLOC_CHECK(cond, msg)                                                              \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::ostringstream mrloc_check_os_;                                                   \
      mrloc_check_os_ << __FILE__ << ':' << __LINE__ << ": internal check failed: " #cond   \
                      << ": " << msg; /* NOLINT */                                          \
      throw ::mrloc::InternalError(mrloc_check_os_.str());                                  \
    }                                                                                       \
  } while (false)
