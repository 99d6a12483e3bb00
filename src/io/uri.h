#pragma once
// glTF URIs: percent-encoding (RFC 3986) and base64 data (RFC 4648), shared by reading and writing.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace io {

// A malformed escape is an error (false) rather than a guess.
bool percent_decode(const std::string& in, std::string* out);
// Escapes everything but unreserved characters and '/', so a relative path stays one.
std::string percent_encode_path(const std::string& path);
// "http:", "file:" ...: the URI names something outside the asset's folder.
bool has_scheme(const std::string& uri);
inline bool is_data_uri(const std::string& uri) { return uri.rfind("data:", 0) == 0; }

// Standard or URL alphabet, padding optional.
bool base64_decode(std::string_view in, std::vector<uint8_t>* out);
std::string base64_encode(std::span<const uint8_t> in);

}  // namespace io
