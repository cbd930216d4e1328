#include "gltf_document.hpp"

#include <array>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "gears/core/error.hpp"
#include "gears/core/paths.hpp"

namespace gears::gltf {

namespace {

constexpr std::uint32_t kMagic = 0x46546C67u;      // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534Au;  // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942u;   // "BIN\0"

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  GEARS_CHECK(in.good(), path, ": cannot open");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nlohmann::json parse(const std::string& path, const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  GEARS_CHECK(j.is_object(), path, ": the glTF JSON does not parse; the file is damaged");
  return j;
}

std::vector<std::uint8_t> base64(const std::string& path, const std::string& text) {
  std::array<int, 256> value{};
  value.fill(-1);
  const std::string digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (size_t i = 0; i < digits.size(); ++i) value[static_cast<unsigned char>(digits[i])] = int(i);
  std::vector<std::uint8_t> out;
  int bits = 0, acc = 0;
  for (const char c : text) {
    if (c == '=') break;
    const int v = value[static_cast<unsigned char>(c)];
    GEARS_CHECK(v >= 0, path, ": a buffer's base64 data URI holds '", c, "'; the file is damaged");
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

/// Buffer b of a .gltf: a data URI or a file relative to the .gltf.
std::vector<std::uint8_t> external_buffer(const std::string& path, const nlohmann::json& buffer,
                                          size_t b) {
  GEARS_CHECK(buffer.contains("uri") && buffer["uri"].is_string(), path, ": buffer ", b,
              " has no uri");
  const std::string uri = buffer["uri"];
  const auto comma = uri.find(',');
  if (uri.rfind("data:", 0) == 0) {
    GEARS_CHECK(
        comma != std::string::npos && uri.substr(0, comma).find(";base64") != std::string::npos,
        path, ": buffer ", b, " has a data URI that is not base64");
    return base64(path, uri.substr(comma + 1));
  }
  GEARS_CHECK(uri.find("://") == std::string::npos, path, ": buffer ", b, " is at ", uri,
              "; gears reads buffers in the file or beside it, not from the network");
  const std::filesystem::path file = std::filesystem::path(path).parent_path() / uri;
  GEARS_CHECK(std::filesystem::exists(file), path, ": buffer ", b, " is the file ", file.string(),
              ", which does not exist");
  return read_file(file.string());
}

/// A .glb's JSON chunk (into doc.json) and, when `with_buffers`, its first BIN chunk, read
/// chunk by chunk: `gears info` needs the JSON alone, which comes first.
void read_glb(const std::string& path, bool with_buffers, Document& doc,
              std::vector<std::uint8_t>& bin, bool& has_bin) {
  std::ifstream in(path, std::ios::binary);
  GEARS_CHECK(in.good(), path, ": cannot open");
  const auto size = static_cast<std::uint64_t>(std::filesystem::file_size(path));
  auto word = [&](const unsigned char* p) {
    std::uint32_t w = 0;
    for (int i = 3; i >= 0; --i) w = (w << 8) | p[i];
    return w;
  };
  unsigned char head[20] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  GEARS_CHECK(in.good() && word(head) == kMagic && word(head + 16) == kJsonChunk, path,
              ": not a binary glTF (.glb); no glTF header and JSON chunk");
  GEARS_CHECK(word(head + 4) == 2, path, ": glTF version ", word(head + 4), "; gears reads glTF 2");
  std::uint64_t at = 12;  // the first chunk's header, already read
  std::uint32_t length = word(head + 12), type = kJsonChunk;
  while (true) {
    GEARS_CHECK(at + 8 + length <= size, path,
                ": a chunk of the .glb is cut short; the file is damaged");
    if (type == kJsonChunk || (type == kBinChunk && !has_bin)) {
      std::vector<std::uint8_t> chunk(length);
      in.read(reinterpret_cast<char*>(chunk.data()), std::streamsize(length));
      GEARS_CHECK(in.good(), path, ": cannot read a chunk of the .glb");
      if (type == kJsonChunk) {
        doc.json = parse(path, std::string(chunk.begin(), chunk.end()));
        if (!with_buffers) return;
      } else {
        bin = std::move(chunk);
        has_bin = true;
      }
    } else {
      in.seekg(std::streamoff(length), std::ios::cur);
    }
    at += 8 + length;
    if (at + 8 > size) return;
    unsigned char chunk_head[8];
    in.read(reinterpret_cast<char*>(chunk_head), 8);
    GEARS_CHECK(in.good(), path, ": cannot read a chunk of the .glb");
    length = word(chunk_head);
    type = word(chunk_head + 4);
  }
}

}  // namespace

Document read_document(const std::string& path, bool with_buffers) {
  Document doc;
  std::vector<std::uint8_t> bin;
  bool has_bin = false;
  if (lower_extension(path) == ".glb") {
    read_glb(path, with_buffers, doc, bin, has_bin);
  } else {
    const std::vector<std::uint8_t> bytes = read_file(path);
    doc.json = parse(path, std::string(bytes.begin(), bytes.end()));
  }
  if (!with_buffers) return doc;
  const nlohmann::json buffers = doc.json.value("buffers", nlohmann::json::array());
  for (size_t b = 0; b < buffers.size(); ++b) {
    if (b == 0 && has_bin && !buffers[b].contains("uri"))
      doc.buffers.push_back(std::move(bin));
    else
      doc.buffers.push_back(external_buffer(path, buffers[b], b));
    const size_t declared = buffers[b].value("byteLength", size_t(0));
    GEARS_CHECK(doc.buffers.back().size() >= declared, path, ": buffer ", b, " holds ",
                doc.buffers.back().size(), " bytes but declares ", declared,
                "; the file is damaged");
  }
  return doc;
}

}  // namespace gears::gltf
