#include "fbx_document.hpp"

#include <cstring>
#include <stdexcept>

namespace demea::fbx {
namespace {

constexpr uint32_t kVersion = 7400;
constexpr size_t kNullRecord = 13;  // three uint32 and a zero name length (versions below 7500)
// The id and footer bytes every binary FBX carries; the SDK checks them against each other.
constexpr char kFileId[] = "\x28\xb3\x2a\xeb\xb6\x24\xcc\xc2\xbf\xc8\xb0\x2a\xa9\x2b\xfc\xf1";
constexpr char kFooterId[] = "\xfa\xbc\xab\x09\xd0\xc8\xd4\x66\xb1\x76\xfb\x83\x1c\xf7\x26\x7e";
constexpr char kFooterMagic[] = "\xf8\x5a\x8c\x6a\xde\xf5\xd9\x7e\xec\xe9\x0c\xe3\x75\x8f\x29\x0b";

template <class T>
void append(std::string& out, T value) {  // little-endian hosts only, as the engine's other writers
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
void patch(std::string& out, size_t at, T value) {
  std::memcpy(&out[at], &value, sizeof(T));
}

uint32_t checked_u32(size_t value) {
  if (value > UINT32_MAX) throw std::length_error("FBX 7.4 records are limited to 4 GiB");
  return static_cast<uint32_t>(value);
}

template <class T>
void append_array(std::string& properties, char code, const std::vector<T>& values) {
  properties += code;
  append<uint32_t>(properties, checked_u32(values.size()));
  append<uint32_t>(properties, 0);  // encoding: uncompressed
  append<uint32_t>(properties, checked_u32(values.size() * sizeof(T)));
  for (const T& v : values) append<T>(properties, v);
}

}  // namespace

Record& Record::add_bool(bool value) {
  properties_ += 'C';
  properties_ += static_cast<char>(value ? 1 : 0);
  ++property_count_;
  return *this;
}

Record& Record::add_int32(int32_t value) {
  properties_ += 'I';
  append(properties_, value);
  ++property_count_;
  return *this;
}

Record& Record::add_int64(int64_t value) {
  properties_ += 'L';
  append(properties_, value);
  ++property_count_;
  return *this;
}

Record& Record::add_double(double value) {
  properties_ += 'D';
  append(properties_, value);
  ++property_count_;
  return *this;
}

Record& Record::add_string(const std::string& value) {
  properties_ += 'S';
  append<uint32_t>(properties_, checked_u32(value.size()));
  properties_ += value;
  ++property_count_;
  return *this;
}

Record& Record::add_raw(const std::string& bytes) {
  properties_ += 'R';
  append<uint32_t>(properties_, checked_u32(bytes.size()));
  properties_ += bytes;
  ++property_count_;
  return *this;
}

Record& Record::add_doubles(const std::vector<double>& values) {
  append_array(properties_, 'd', values);
  ++property_count_;
  return *this;
}

Record& Record::add_int32s(const std::vector<int32_t>& values) {
  append_array(properties_, 'i', values);
  ++property_count_;
  return *this;
}

Record& Record::child(const std::string& name) {
  children_.push_back(std::make_unique<Record>(name));
  return *children_.back();
}

Record& Record::property(const std::string& name, const std::string& type, const std::string& label,
                         const std::string& flags) {
  return child("P").add_string(name).add_string(type).add_string(label).add_string(flags);
}

void Record::serialise(std::string& out) const {
  if (name_.size() > 255) throw std::length_error("FBX record names are limited to 255 bytes");
  const size_t start = out.size();
  append<uint32_t>(out, 0);  // end offset, patched below
  append<uint32_t>(out, property_count_);
  append<uint32_t>(out, checked_u32(properties_.size()));
  out += static_cast<char>(name_.size());
  out += name_;
  out += properties_;
  for (const auto& c : children_) c->serialise(out);
  if (!children_.empty() || property_count_ == 0) out.append(kNullRecord, '\0');
  patch<uint32_t>(out, start, checked_u32(out.size()));
}

Record file_id_record() {
  Record id("FileId");
  id.add_raw(std::string(kFileId, 16));
  return id;
}

std::string serialise_document(const std::vector<const Record*>& top_level) {
  std::string out("Kaydara FBX Binary  ", 20);
  out += '\0';
  out += '\x1a';
  out += '\0';
  append<uint32_t>(out, kVersion);
  for (const Record* r : top_level) r->serialise(out);
  out.append(kNullRecord, '\0');
  out.append(kFooterId, 16);
  out.append(4, '\0');
  const size_t pad = 16 - (out.size() % 16);  // a full 16 when already aligned, as the SDK writes
  out.append(pad, '\0');
  append<uint32_t>(out, kVersion);
  out.append(120, '\0');
  out.append(kFooterMagic, 16);
  return out;
}

}  // namespace demea::fbx
