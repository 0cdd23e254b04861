#pragma once
/// aeroqp version, kept equal to pyproject.toml and CMakeLists.txt.
namespace aeroqp {
const char* version();
}  // namespace aeroqp
