// libFuzzer target: what read_surface does with a VTK file, legacy .vtk (ASCII and BINARY) or,
// for an input that starts with '<', XML PolyData .vtp (ascii, inline base64, appended raw and
// base64), then the topology and self-intersection checks, on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/fuzz.hpp"
#include "mesh/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  erythro::fuzz::expect_clean([&] {
    const bool xml = !text.empty() && text[0] == '<';
    erythro::mesh::FaceList f = xml ? erythro::mesh::parse_vtp(text, "fuzz.vtp")
                                    : erythro::mesh::parse_vtk(text, "fuzz.vtk");
    erythro::mesh::validated_surface(std::move(f), "fuzz.vtk");
  });
  return 0;
}
