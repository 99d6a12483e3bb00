#pragma once
// Checked access to the glTF JSON: each helper fails with "FILE: PLACE.key: problem".
#include <cstdint>
#include <string>

#include "io/document.h"
#include "io/error.h"

namespace io {

// The member `key` of an object, or nullptr when absent (or when j is not an object).
inline const Json* member(const Json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

inline Json* member(Json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

inline size_t array_size(const Json& j, const std::string& file, const std::string& place) {
  if (!j.is_array()) fail(file, place, "not an array");
  return j.size();
}

// A non-negative integer member; absent gives 0 unless required.
inline uint64_t get_uint(const Json& obj, const char* key, const std::string& file, const std::string& place,
                         bool required) {
  const Json* v = member(obj, key);
  std::string at = place.empty() ? std::string(key) : place + "." + key;
  if (!v) {
    if (required) fail(file, at, "missing");
    return 0;
  }
  if (!v->is_number_unsigned()) fail(file, at, "must be a non-negative integer");
  return v->get<uint64_t>();
}

inline std::string get_string(const Json& obj, const char* key, const std::string& fallback = "") {
  const Json* v = member(obj, key);
  return v && v->is_string() ? v->get<std::string>() : fallback;
}

}  // namespace io
