// Ctrl-C for the `mrloc` binary only (docs/formats.md §1, "Interruption"): SIGINT and SIGTERM
// stop the program at once, with one line on stderr and exit status 130 (SIGINT) or 143
// (SIGTERM). The temporaries of the writes under way are removed first, and every output already
// renamed into place is whole, so the same command, run again, resumes where it stopped.
#pragma once

namespace mrloc {

// Call first in main(): installs the handler of both signals and starts the thread that acts on
// them.
void InstallInterruptHandler();

}  // namespace mrloc
