// The top level's interrupt handling (interrupt.h). The signal handler only writes the signal's
// number to a pipe (async-signal-safe, and right whichever thread the signal lands on, including
// threads that libraries started before main); a thread of its own reads it and does the rest,
// which need not be async-signal-safe.
#include "pipeline/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "estimate/common/temporary.h"

namespace mrloc {
namespace {

int g_pipe[2] = {-1, -1};

extern "C" void OnSignal(int sig) {
  const int saved = errno;
  const unsigned char b = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = ::write(g_pipe[1], &b, 1);
  errno = saved;
}

}  // namespace

void InstallInterruptHandler() {
  if (::pipe(g_pipe) != 0) return;  // no handler: the signals keep their default action
  std::thread([] {
    unsigned char b = 0;
    while (::read(g_pipe[0], &b, 1) != 1) {
    }
    const int sig = b;
    RemoveOwnTemporaries();  // and no new one: the registry stays locked until exit
    if (isatty(STDERR_FILENO)) std::fputc('\n', stderr);  // end a progress line
    std::fprintf(stderr,
                 "mrloc: interrupted (%s): the outputs written so far are whole; run the same command again to resume\n",
                 sig == SIGINT ? "SIGINT" : "SIGTERM");
    std::fflush(stderr);
    std::_Exit(128 + sig);
  }).detach();
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace mrloc
