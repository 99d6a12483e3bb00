// OutputFile::write_pieces hands the kernel the pieces where they lie (writev); what lands in the
// file must be exactly write() of each piece in turn, whatever the sizes and however many.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <span>
#include <thread>
#include <vector>

#include "files.h"
#include "io/error.h"
#include "io/output.h"
#include "math_rng.h"

namespace {

// Pieces of awkward sizes (empty ones, single bytes, one past a MiB) and more of them than one
// writev takes (IOV_MAX 1024), with their concatenation as the expectation.
struct Pieces {
  std::vector<std::vector<uint8_t>> owned;
  std::vector<std::span<const uint8_t>> spans;
  std::vector<uint8_t> all;
};

Pieces make_pieces(uint64_t seed) {
  mtest::SplitMix r(seed);
  Pieces p;
  for (int i = 0; i < 2500; ++i) {
    const size_t size = i == 700 ? (1u << 20) + 1 : i % 97 == 0 ? 0 : size_t(r.next(0, 3000));
    std::vector<uint8_t> b(size);
    for (uint8_t& c : b) c = uint8_t(r.next(0, 256));
    p.owned.push_back(std::move(b));
  }
  for (const auto& b : p.owned) {
    p.spans.emplace_back(b);
    p.all.insert(p.all.end(), b.begin(), b.end());
  }
  return p;
}

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

TEST(OutputPieces, LandAsTheirConcatenationAmidBufferedWrites) {
  const Pieces p = make_pieces(7);
  const std::string path = (testfiles::temp_dir() / "pieces.bin").string();
  {
    io::OutputFile f(path);
    f.write("head", 4);  // buffered bytes go out before the pieces
    f.write_pieces(p.spans);
    f.write("tail", 4);
    EXPECT_EQ(f.bytes, 8 + p.all.size());
    f.sync();
    f.commit();
  }
  std::vector<uint8_t> want = {'h', 'e', 'a', 'd'};
  want.insert(want.end(), p.all.begin(), p.all.end());
  want.insert(want.end(), {'t', 'a', 'i', 'l'});
  EXPECT_EQ(read_all(path), want);
}

// A pipe takes 64 KiB at a time, and a reader that takes less each read leaves writev to block
// and go on; the bytes must arrive whole and in order.
TEST(OutputPieces, ThroughAPipeToASlowReader) {
  const Pieces p = make_pieces(8);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::vector<uint8_t> got;
  std::thread reader([&] {
    uint8_t buf[777];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) got.insert(got.end(), buf, buf + n);
  });
  {
    io::OutputFile f("/dev/fd/" + std::to_string(fds[1]));
    f.write_pieces(p.spans);
    f.commit();
  }
  ::close(fds[1]);
  reader.join();
  ::close(fds[0]);
  EXPECT_EQ(got, p.all);
}

TEST(OutputPieces, AFullDeviceIsAnErrorNamingTheFile) {
  const Pieces p = make_pieces(9);
  try {
    io::OutputFile f("/dev/full");
    f.write_pieces(p.spans);
    f.commit();
    FAIL() << "no error";
  } catch (const io::Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("write failed"), std::string::npos) << e.what();
  }
}

}  // namespace
