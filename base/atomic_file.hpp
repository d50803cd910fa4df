#pragma once
// Atomic file output: the content goes to "<path>.tmp.<pid>" and is renamed over `path` only
// when complete, so readers never see a partial file and an interrupted run loses nothing.
#include <functional>
#include <ostream>
#include <string>

namespace erythro {

// Calls `write` with a stream on a temporary file, then renames it to `path`. Throws
// erythro::Error naming `path` if the file cannot be created, written or renamed.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                      bool binary = false);

}  // namespace erythro
