// libFuzzer target: what read_surface does with an OBJ file (CGAL's OBJ reader, erythro's checks
// of its polygon soup, the topology checks and the self-intersection check), on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/fuzz.hpp"
#include "mesh/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  erythro::fuzz::expect_clean([&] {
    erythro::mesh::FaceList f = erythro::mesh::parse_obj(text, "fuzz.obj");
    erythro::mesh::validated_surface(std::move(f), "fuzz.obj");
  });
  return 0;
}
