#pragma once
// Temporary files of the tests, named per process: the Release and the sanitizer suites, and
// the jobs of one `ctest -j`, run at once, and a fixed name in /tmp would let one process read
// or delete another's file.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace erythro::test_support {

// <tmp>/erythro_test_<pid>/, created on first use and removed with everything in it when the
// process exits.
inline const std::filesystem::path& process_temp_dir() {
  struct Dir {
    std::filesystem::path path;
    Dir()
        : path(std::filesystem::temp_directory_path() /
               ("erythro_test_" + std::to_string(::getpid()))) {
      std::filesystem::remove_all(path);  // a dead process of the same pid left it
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Dir dir;
  return dir.path;
}

// A file `name` in this process's temporary directory.
inline std::string temp_path(const std::string& name) {
  return (process_temp_dir() / name).string();
}

// Writes `text` to temp_path(name) and returns the path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

}  // namespace erythro::test_support
