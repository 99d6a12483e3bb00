#include "io/error.h"

namespace io {

std::string where(const std::string& file, const std::string& place, const std::string& problem) {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (!place.empty()) s += ": " + place;
  s += ": " + problem;
  return s;
}

void fail(const std::string& file, const std::string& place, const std::string& problem) {
  throw Error(where(file, place, problem));
}

}  // namespace io
