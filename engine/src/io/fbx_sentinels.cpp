#include "io/fbx_sentinels.hpp"

#include <cstdint>
#include <cstring>

#include "demea/error.hpp"

namespace demea::detail {
namespace {

constexpr size_t kHeader = 27;     // "Kaydara FBX Binary  \0\x1a\0" and uint32 version
constexpr size_t kNullRecord = 25;  // three uint64 and a zero name length (version >= 7500)

struct Node {
  std::string head;  // name length, name and property list, copied as they are
  uint64_t property_count = 0, property_bytes = 0;
  std::vector<Node> children;
};

class Parser {
 public:
  Parser(const std::vector<char>& bytes, const std::string& where) : bytes_(bytes), where_(where) {}

  uint64_t u64(size_t at) const {
    if (at + 8 > bytes_.size()) throw Error(where_, "FBX record runs past the end of the file");
    uint64_t value = 0;
    std::memcpy(&value, bytes_.data() + at, 8);  // FBX is little-endian, as are the hosts we build for
    return value;
  }

  bool is_null_record(size_t at) const {
    if (at + kNullRecord > bytes_.size()) return false;
    for (size_t k = 0; k < kNullRecord; ++k)
      if (bytes_[at + k] != 0) return false;
    return true;
  }

  // Parses the record at `at`; returns the offset after it.
  size_t node(size_t at, Node* out) const {
    const uint64_t end = u64(at);
    out->property_count = u64(at + 8);
    out->property_bytes = u64(at + 16);
    if (at + 24 >= bytes_.size() || end > bytes_.size() || end <= at) throw Error(where_, "FBX record is corrupt");
    const auto name_length = static_cast<unsigned char>(bytes_[at + 24]);
    const size_t properties_end = at + 25 + name_length + out->property_bytes;
    if (properties_end > end) throw Error(where_, "FBX record is corrupt");
    out->head.assign(bytes_.data() + at + 24, properties_end - (at + 24));
    size_t p = properties_end;
    while (p < end) {
      if (p + kNullRecord == end && is_null_record(p)) return end;
      out->children.emplace_back();
      p = node(p, &out->children.back());
    }
    return end;
  }

 private:
  const std::vector<char>& bytes_;
  const std::string& where_;
};

void put_u64(std::vector<char>* out, size_t at, uint64_t value) { std::memcpy(out->data() + at, &value, 8); }

void write_node(const Node& n, std::vector<char>* out) {
  const size_t start = out->size();
  out->resize(start + 24);
  put_u64(out, start + 8, n.property_count);
  put_u64(out, start + 16, n.property_bytes);
  out->insert(out->end(), n.head.begin(), n.head.end());
  for (const Node& child : n.children) write_node(child, out);
  if (!n.children.empty()) out->resize(out->size() + kNullRecord, 0);
  put_u64(out, start, out->size());
}

}  // namespace

std::vector<char> terminate_fbx_child_lists(const std::vector<char>& bytes, const std::string& where) {
  static const char kMagic[] = "Kaydara FBX Binary  ";
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw Error(where, "Assimp did not write a binary FBX file");
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 23, 4);
  if (version < 7500) throw Error(where, "FBX version " + std::to_string(version) + " (expected 7500 or later)");
  const Parser parser(bytes, where);
  std::vector<Node> top;
  size_t p = kHeader;
  while (!parser.is_null_record(p)) {
    top.emplace_back();
    p = parser.node(p, &top.back());
  }
  std::vector<char> out(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(kHeader));
  for (const Node& n : top) write_node(n, &out);
  out.insert(out.end(), bytes.begin() + static_cast<std::ptrdiff_t>(p), bytes.end());  // null record, footer
  return out;
}

}  // namespace demea::detail
