# erythro::base: what every layer shares and none owns: the error type, atomic file output, the
# strict CSV reader, number formatting. Depends on nothing of the project.
add_library(erythro_base
  atomic_file.cpp
  csv.cpp)
erythro_library(base)
