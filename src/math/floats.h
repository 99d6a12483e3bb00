#pragma once
// Long float arrays: the finite check every decoded key, every curve's keys and every written
// value go through, and the array that holds keys in place or owns them (tracks' keys, curves').
#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <span>
#include <utility>
#include <vector>

namespace math {

// It runs sixteen floats a loop in GCC vector types (plain SSE2, which GCC does not reach from
// the scalar loop) with no early exit.
inline bool all_finite(std::span<const float> v) {
  using U32x4 = uint32_t __attribute__((vector_size(16)));
  constexpr uint32_t kExponent = 0x7F800000u;  // all ones: infinite or NaN
  const size_t n = v.size();
  const float* p = v.data();
  U32x4 bad = {0, 0, 0, 0};
  size_t i = 0;
  // memcpy: unaligned loads of the floats' bits.
  for (; i + 16 <= n; i += 16) {
    U32x4 a, b, c, d;
    std::memcpy(&a, p + i, 16), std::memcpy(&b, p + i + 4, 16), std::memcpy(&c, p + i + 8, 16), std::memcpy(&d, p + i + 12, 16);
    bad |= U32x4((a & kExponent) == kExponent) | U32x4((b & kExponent) == kExponent) |
           U32x4((c & kExponent) == kExponent) | U32x4((d & kExponent) == kExponent);
  }
  for (; i + 4 <= n; i += 4) {
    U32x4 a;
    std::memcpy(&a, p + i, 16);
    bad |= U32x4((a & kExponent) == kExponent);
  }
  uint32_t tail = bad[0] | bad[1] | bad[2] | bad[3];
  for (; i < n; ++i) tail |= uint32_t((std::bit_cast<uint32_t>(v[i]) & kExponent) == kExponent);
  return tail == 0;
}

// A float array read in place from memory that outlives it (a loaded file's floats) or owned: a
// bake reads tens of MiB of keys, and in place they are neither copied nor given fresh pages.
// Reads as a const std::vector<float> does; writes go through edit(), which copies first.
struct Floats {
  Floats() = default;
  Floats(std::vector<float> v) : owned(std::move(v)), view(owned) {}  // NOLINT: owned floats convert
  Floats(std::initializer_list<float> v) : Floats(std::vector<float>(v)) {}
  static Floats in_place(std::span<const float> file) {
    Floats f;
    f.view = file;
    return f;
  }
  // A copy owns what the original owns and views what it views; a move keeps the buffer.
  Floats(const Floats& o)
      : owned(o.owned), view(o.owns() ? std::span<const float>(owned) : o.view), checked_(o.checked_) {}
  Floats(Floats&& o) noexcept : owned(std::move(o.owned)), view(o.view), checked_(o.checked_) {
    o.view = {};
    o.checked_ = false;
  }
  Floats& operator=(Floats o) noexcept {
    owned.swap(o.owned);
    std::swap(view, o.view);
    std::swap(checked_, o.checked_);
    return *this;
  }
  Floats& operator=(std::initializer_list<float> v) { return *this = Floats(v); }

  const float* data() const { return view.data(); }
  size_t size() const { return view.size(); }
  bool empty() const { return view.empty(); }
  const float& operator[](size_t i) const { return view[i]; }
  const float* begin() const { return view.data(); }
  const float* end() const { return view.data() + view.size(); }
  const float& front() const { return view.front(); }
  const float& back() const { return view.back(); }
  operator std::span<const float>() const { return view; }  // NOLINT: every reader takes a span
  using value_type = float;  // a container to tests' printers
  using const_iterator = const float*;
  using iterator = const float*;
  friend bool operator==(const Floats& a, std::span<const float> b) { return std::equal(a.begin(), a.end(), b.begin(), b.end()); }
  friend bool operator==(const Floats& a, const Floats& b) { return a == b.view; }
  friend bool operator==(const Floats& a, const std::vector<float>& b) { return a == std::span<const float>(b); }

  bool owns() const { return !owned.empty() && view.data() == owned.data(); }
  // The floats to change in place (copied out of the file first when they are its own).
  std::span<float> edit() {
    if (!owns() && !view.empty()) *this = Floats(std::vector<float>(view.begin(), view.end()));
    checked_ = false;
    return owned;
  }
  // Whoever checked these floats says so (anim's key checks: finite; times also increasing), and
  // whoever reads them need not check again; any change forgets it.
  void mark_checked() { checked_ = true; }
  bool checked() const { return checked_; }

  // Appends v (which may be these floats' own), copying the file's floats out first as edit() does.
  void append(std::span<const float> v) {
    std::vector<float> tail(v.begin(), v.end());
    edit();
    owned.insert(owned.end(), tail.begin(), tail.end());
    view = owned;
  }
  // vector's insert, for code that builds a track key by key.
  void insert(const float* at, std::initializer_list<float> v) {
    const size_t i = size_t(at - begin());
    std::vector<float> all(view.begin(), view.end());
    all.insert(all.begin() + long(i), v);
    *this = Floats(std::move(all));  // unchecked
  }

 private:
  std::vector<float> owned;
  std::span<const float> view;  // owned, the file's floats, or empty
  bool checked_ = false;
};


}  // namespace math
