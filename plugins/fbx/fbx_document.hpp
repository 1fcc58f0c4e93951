#pragma once
// A binary FBX 7.4 document: records with typed properties and nested records, serialised the
// way Autodesk's SDK and Blender's importer read them (little-endian, 32-bit end offsets, a
// 13-byte null record after every child list and after a record with neither properties nor
// children, the fixed file id and footer).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace demea::fbx {

class Record {
 public:
  explicit Record(std::string name) : name_(std::move(name)) {}

  Record& add_bool(bool value);
  Record& add_int32(int32_t value);
  Record& add_int64(int64_t value);
  Record& add_double(double value);
  Record& add_string(const std::string& value);  // may hold "\0\1" (FBX's name::class separator)
  Record& add_raw(const std::string& bytes);
  Record& add_doubles(const std::vector<double>& values);
  Record& add_int32s(const std::vector<int32_t>& values);

  // A new child record, owned by this one.
  Record& child(const std::string& name);
  // A Properties70 "P" entry: name, type, label, flags, then the values added by the caller.
  Record& property(const std::string& name, const std::string& type, const std::string& label,
                   const std::string& flags = "");

  void serialise(std::string& out) const;

 private:
  std::string name_;
  std::string properties_;  // type code and payload of each property, in order
  uint32_t property_count_ = 0;
  std::vector<std::unique_ptr<Record>> children_;
};

// The FileId record (the fixed id the footer matches), to follow FBXHeaderExtension.
Record file_id_record();

// The whole file: header (version 7400), the top-level records, the closing null record and footer.
std::string serialise_document(const std::vector<const Record*>& top_level);

}  // namespace demea::fbx
