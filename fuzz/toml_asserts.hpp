#pragma once
// Force-included into fuzz_scene's translation units (fuzz/CMakeLists.txt): toml++'s internal
// debug assertions off, as in the library erythro links (Debian's libtomlplusplus.so, built
// with NDEBUG by GCC, where TOML_ASSERT and TOML_ASSERT_ASSUME expand to nothing).
//
// Why: toml++ 3.3.0 asserts a precondition of parse_key() that malformed table headers such as
// "[\x01" or "[[[1]]]" reach (upstream: marzer/tomlplusplus pull request 301, "Fix precondition
// violation in parse_key when parsing '[[[' table headers"). Without the assertion the parser
// goes on to report an ordinary toml::parse_error ("expected bare key starting character or
// string delimiter"), which Scene turns into "file:line:column: ...". ASan and UBSan still check
// the parser; only its own assert() calls are gone.
#define TOML_ASSERT(expr) static_assert(true)
