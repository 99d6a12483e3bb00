// The loader and `inspect`, table and JSON: the whole input is the file.
#include "driver.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view file(reinterpret_cast<const char*>(data), size);
  fuzz::run_commands(file, file, {{"inspect", "{in}"}, {"inspect", "--json", "{in}"}});
  return 0;
}
