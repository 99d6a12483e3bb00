#pragma once
// The error convention, one for every room: a function that cannot do its work throws io::Error
// when the input is wrong (exit 1) or io::UsageError when the user's choice does not fit (exit 2),
// each carrying the finished one-line message ("FILE: PLACE: problem; what to do"). validate()
// methods return "" or that message for their caller to throw. Only cli::run catches, prints
// and picks the exit code.
#include <stdexcept>
#include <string>

namespace io {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "file: place: problem", leaving out empty parts.
std::string where(const std::string& file, const std::string& place, const std::string& problem);

[[noreturn]] void fail(const std::string& file, const std::string& place, const std::string& problem);

}  // namespace io
