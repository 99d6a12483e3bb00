#pragma once
// One error type for everything that reads or writes a file: the message is already the one line
// the user sees ("FILE: PLACE: problem"), so callers only catch, print and pick an exit code.
#include <stdexcept>
#include <string>

namespace io {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "file: place: problem", leaving out empty parts.
std::string where(const std::string& file, const std::string& place, const std::string& problem);

[[noreturn]] void fail(const std::string& file, const std::string& place, const std::string& problem);

}  // namespace io
