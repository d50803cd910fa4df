// libFuzzer target: what read_surface does with an STL file, ASCII or binary (CGAL's STL parsers,
// erythro's checks of the size and the coordinates, the topology checks and the self-intersection
// check), on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/fuzz.hpp"
#include "mesh/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  erythro::fuzz::expect_clean([&] {
    erythro::mesh::FaceList f = erythro::mesh::parse_stl(text, "fuzz.stl");
    erythro::mesh::validated_surface(std::move(f), "fuzz.stl");
  });
  return 0;
}
