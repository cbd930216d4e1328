/// @file
/// @brief A glTF 2.0 file read as its JSON and its buffers' bytes (.glb: the JSON and BIN
/// chunks; .gltf: base64 data URIs and files beside it). Read without tinygltf: Debian's libdraco
/// exports a tinygltf of its own, and where it comes first in a link line the dynamic linker
/// binds tinygltf's loader to draco's copy, which crashed on our files (docs/VIEWER.md).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gears::gltf {

struct Document {
  nlohmann::json json;
  std::vector<std::vector<std::uint8_t>> buffers;  ///< one per buffer of the JSON
};

/// Reads `path`; `with_buffers` false reads the JSON alone. Throws gears::Error naming the file
/// and what is wrong with it.
Document read_document(const std::string& path, bool with_buffers = true);

}  // namespace gears::gltf
