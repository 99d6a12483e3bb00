// From glTF animations to Tracks: decode each channel's sampler and check it against the spec's
// rules, collecting every problem (an error drops that track, a warning keeps it).
#include "anim/read.h"

#include <bit>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "anim/pointer.h"
#include "io/error.h"
#include "io/gltf.h"
#include "io/json_util.h"
#include "io/text.h"
#include "math/floats.h"

namespace anim {

namespace {

using io::Json;
using io::member;

std::string fmt(double v) { return io::number(v); }

// Four lanes of GCC vector types: plain SSE2, which GCC does not reach from the scalar loops.
using F32x4 = float __attribute__((vector_size(16)));
using I32x4 = int32_t __attribute__((vector_size(16)));

// Whether every quaternion's squared length, summed in double as normalize_rotations does, is
// within 1.9e-6 of 1, screened in float four keys at a time: a float sum of four squares is within
// 7 * 2^-24 * len^2 (below 1e-6 for len^2 < 2) of the exact one, so a float result within 0.9e-6
// of 1 puts the double one within 1.9e-6. False means: ask the double loop.
bool unit_in_float(const float* q, size_t keys) {
  I32x4 off = {0, 0, 0, 0};
  const F32x4 one = {1, 1, 1, 1}, tolerance = {0.9e-6f, 0.9e-6f, 0.9e-6f, 0.9e-6f};
  size_t k = 0;
  for (; k + 4 <= keys; k += 4, q += 16) {
    F32x4 a, b, c, d;
    std::memcpy(&a, q, 16), std::memcpy(&b, q + 4, 16), std::memcpy(&c, q + 8, 16), std::memcpy(&d, q + 12, 16);
    a *= a, b *= b, c *= c, d *= d;
    // Lane j of the sum: key j's (x^2 + z^2) + (y^2 + w^2).
    const F32x4 ab = __builtin_shufflevector(a, b, 0, 4, 1, 5) + __builtin_shufflevector(a, b, 2, 6, 3, 7);
    const F32x4 cd = __builtin_shufflevector(c, d, 0, 4, 1, 5) + __builtin_shufflevector(c, d, 2, 6, 3, 7);
    const F32x4 len2 = __builtin_shufflevector(ab, cd, 0, 1, 4, 5) + __builtin_shufflevector(ab, cd, 2, 3, 6, 7);
    const F32x4 e = len2 - one;
    off |= (e > tolerance) | (-e > tolerance);
  }
  for (; k < keys; ++k, q += 4) {
    const float e = (q[0] * q[0] + q[2] * q[2]) + (q[1] * q[1] + q[3] * q[3]) - 1.0f;
    off[0] |= -int32_t(e > 0.9e-6f || -e > 0.9e-6f);
  }
  return (off[0] | off[1] | off[2] | off[3]) == 0;
}

// An accessor's floats: in place when the file holds them as they are, else decoded. Either way
// every range is checked and the floats count against the memory bound (io/document.h).
Floats accessor_floats(const io::Document& doc, int accessor) {
  const std::span<const float> in_place = io::view_accessor_floats(doc, accessor);
  return in_place.empty() ? Floats(io::read_accessor_floats(doc, accessor)) : Floats::in_place(in_place);
}

struct Reader {
  const io::Document& doc;
  std::vector<Problem>& problems;
  std::string place;  // "animations[a] "name" channels[c]"
  bool failed = false;

  void problem(bool error, const std::string& what) {
    problems.push_back({error, io::where(io::display_name(doc), place, what)});
    if (error) failed = true;
  }

  // Returns nullptr (and records an error) when the node index is bad.
  const Json* node(int index) {
    const Json* nodes = member(doc.json, "nodes");
    if (!nodes || !nodes->is_array() || index < 0 || size_t(index) >= nodes->size()) {
      problem(true, "target node " + std::to_string(index) + " is out of range");
      return nullptr;
    }
    return &(*nodes)[index];
  }

  bool check_times(std::span<const float> t) {
    // One branch-free pass for the common, valid case; the loop below only runs to say what is wrong.
    bool ok = !t.empty() && t[0] >= 0 && t[0] <= FLT_MAX;
    for (size_t k = 1; k < t.size(); ++k) ok &= int(t[k] > t[k - 1]) & int(t[k] <= FLT_MAX);
    if (ok) return true;
    for (size_t k = 0; k < t.size(); ++k) {
      if (!std::isfinite(t[k])) {
        problem(true, "key time " + std::to_string(k) + " is not finite");
        return false;
      }
      if (t[k] < 0) {
        problem(true, "key time " + std::to_string(k) + " is negative (" + fmt(t[k]) + ")");
        return false;
      }
      if (k > 0 && !(t[k] > t[k - 1])) {
        problem(true, "key times must strictly increase: times[" + std::to_string(k) + "] = " + fmt(t[k]) +
                          " is not after times[" + std::to_string(k - 1) + "] = " + fmt(t[k - 1]));
        return false;
      }
    }
    return true;
  }

  // What the steps of one channel hand on: the raw target path, what a node pointer drives, and
  // the sampler's accessors.
  struct Channel {
    std::string path;             // target.path as written
    Path drives = Path::Pointer;  // for a pointer track: the node path it drives, if any
    int drives_node = -1;
    int in_acc = -1, out_acc = -1;
    int out_type = 0;             // the output accessor's componentType, and whether normalized
    bool out_normalized = false;
  };

  // The target: a node's TRS or weights, or a KHR_animation_pointer (node pointers obey the rules
  // of the node channel they stand for). False when the channel cannot be read.
  bool read_target(const Json& channel, Targets& targets, Track& tr, Channel& ch) {
    const Json* target = member(channel, "target");
    if (!target || !target->is_object()) return problem(true, "has no target"), false;
    ch.path = io::get_string(*target, "path");
    const Json* node_json = member(*target, "node");
    if (ch.path == "pointer") {
      const Json* ext = member(*target, "extensions");
      const Json* ptr = ext ? member(*ext, "KHR_animation_pointer") : nullptr;
      const Json* p = ptr ? member(*ptr, "pointer") : nullptr;
      if (!p || !p->is_string() || p->get<std::string>().empty() || p->get<std::string>()[0] != '/')
        return problem(true, "path \"pointer\" without a KHR_animation_pointer JSON pointer"), false;
      tr.path = Path::Pointer;
      tr.pointer = p->get<std::string>();
      int pn;
      if (!parse_node_pointer(tr.pointer, &pn, &ch.drives)) {
        tr.property = resolve_pointer(doc.json, tr.pointer);
        if (tr.property.resolved && !targets.pointers.insert(tr.pointer).second)
          tr.property.resolved = false, tr.property.problem = "is a second channel on the same property in this animation";
        return true;
      }
      if (!node(pn)) return false;
      if (member(*node(pn), "matrix")) return problem(true, "pointer " + tr.pointer + " targets a node that has a matrix"), false;
      if (!targets.nodes.insert({pn, int(ch.drives)}).second)
        return problem(true, "a second channel on node " + std::to_string(pn) + " " + path_name(ch.drives) + " in the same animation"),
               false;
      ch.drives_node = pn;
      return true;
    }
    if (ch.path != "translation" && ch.path != "rotation" && ch.path != "scale" && ch.path != "weights")
      return problem(true, "unknown target path \"" + ch.path + "\""), false;
    tr.path = ch.path == "translation" ? Path::Translation : ch.path == "rotation" ? Path::Rotation
            : ch.path == "scale"       ? Path::Scale       : Path::Weights;
    if (!node_json) return problem(false, "has no target node; viewers ignore it, and so does gltf-bake"), false;
    if (!node_json->is_number_unsigned()) return problem(true, "target node is not a non-negative integer"), false;
    if (node_json->get<uint64_t>() > uint64_t(INT32_MAX))
      return problem(true, "target node " + std::to_string(node_json->get<uint64_t>()) + " is out of range"), false;
    tr.node = node_json->get<int>();
    const Json* n = node(tr.node);
    if (!n) return false;
    if (member(*n, "matrix"))
      return problem(true, "targets node " + std::to_string(tr.node) + " \"" + io::get_string(*n, "name") +
                               "\", which has a matrix (animated nodes must use translation/rotation/scale)"),
             false;
    if (!targets.nodes.insert({tr.node, int(tr.path)}).second)
      return problem(true, "a second channel on node " + std::to_string(tr.node) + " " + ch.path + " in the same animation"), false;
    return true;
  }

  // The sampler: interpolation, input and output accessors, and the component types the spec
  // allows (float times; float translation and scale; float or normalized (u)byte/(u)short
  // rotations (signed) and weights, KHR_mesh_quantization).
  bool read_sampler(const Json& anim, const Json& channel, Track& tr, Channel& ch) {
    const Json* samplers = member(anim, "samplers");
    const Json* s = member(channel, "sampler");
    if (!s || !s->is_number_unsigned() || !samplers || !samplers->is_array() || s->get<uint64_t>() >= samplers->size())
      return problem(true, "sampler index is missing or out of range"), false;
    tr.sampler = s->get<int>();
    const std::string sp = "samplers[" + std::to_string(tr.sampler) + "]";
    const Json& sampler = (*samplers)[tr.sampler];
    if (const Json* i = member(sampler, "interpolation"); i && !i->is_string())
      return problem(true, sp + ".interpolation is not a string"), false;
    std::string interp = io::get_string(sampler, "interpolation", "LINEAR");
    if (!io::parse_interpolation(interp, &tr.interpolation))
      return problem(true, sp + " has unknown interpolation \"" + interp + "\""), false;

    const Json* in = member(sampler, "input");
    const Json* outp = member(sampler, "output");
    if (!in || !in->is_number_unsigned() || !outp || !outp->is_number_unsigned())
      return problem(true, sp + " needs input and output accessors"), false;
    const Json* accessors = member(doc.json, "accessors");
    const uint64_t accessor_total = accessors && accessors->is_array() ? accessors->size() : 0;
    if (in->get<uint64_t>() >= accessor_total || outp->get<uint64_t>() >= accessor_total)
      return problem(true, sp + " names accessor " + std::to_string(std::max(in->get<uint64_t>(), outp->get<uint64_t>())) +
                               " of " + std::to_string(accessor_total)),
             false;
    ch.in_acc = in->get<int>();
    ch.out_acc = outp->get<int>();

    bool in_norm = false, out_norm = false;
    if (io::accessor_component_type(doc, ch.in_acc, &in_norm) != io::kFloat)
      return problem(true, "sampler input accessor " + std::to_string(ch.in_acc) + " is not FLOAT"), false;
    const int out_type = io::accessor_component_type(doc, ch.out_acc, &out_norm);
    ch.out_type = out_type;
    ch.out_normalized = out_norm;
    const Path checked = tr.path == Path::Pointer ? ch.drives : tr.path;
    const bool out_ok = out_type == io::kFloat ||
                        (checked == Path::Rotation && out_norm && (out_type == io::kByte || out_type == io::kShort)) ||
                        (checked == Path::Weights && out_norm && out_type != io::kUnsignedInt) || checked == Path::Pointer;
    if (!out_ok)
      return problem(true, "output accessor " + std::to_string(ch.out_acc) + " has componentType " + std::to_string(out_type) +
                               (out_norm ? " (normalized)" : "") + ", which " + path_name(checked) + " does not allow"),
             false;
    return true;
  }

  // Floats per key: 3 or 4 for TRS, the morph target count for weights, for a pointer what its
  // output holds per key (a pointer to an array such as /meshes/0/weights stores several scalars).
  int key_width(const Track& tr, const Channel& ch, size_t n, int out_components, uint64_t out_count) {
    switch (tr.path) {
      case Path::Translation: case Path::Scale: return 3;
      case Path::Rotation: return 4;
      case Path::Weights: {
        const int width = morph_target_count(doc, tr.node);
        if (width == 0) problem(true, "weights channel on node " + std::to_string(tr.node) + ", whose mesh has no morph targets");
        return width;
      }
      case Path::Pointer: {
        const uint64_t per = uint64_t(tr.interpolation == Interpolation::CubicSpline ? 3 : 1) * n;
        if (out_count == 0 || out_count % per != 0) {
          problem(true, "output accessor " + std::to_string(ch.out_acc) + " has " + std::to_string(out_count) +
                            " elements, not a multiple of the " + std::to_string(per) + " the keys need");
          return 0;
        }
        return out_components * int(out_count / per);
      }
    }
    return 0;
  }

  // The keys: times checked, output counted against them, values decoded, CUBICSPLINE split into
  // in-tangents, values and out-tangents. Decoding throws io::Error for malformed accessors: that
  // makes the whole file unreadable.
  // The input accessor's times into tr.times, checked; the timeline the channel before read, when
  // it is the same accessor, shared (counted against the memory bound like a decode).
  bool read_times(Track& tr, int accessor, Targets& targets) {
    if (accessor == targets.times_accessor && io::spend(doc, targets.times.size() * sizeof(float))) {
      tr.times = targets.times;
      return true;
    }
    tr.times = accessor_floats(doc, accessor);
    if (!check_times(tr.times)) return false;
    tr.times.mark_checked();
    targets.times_accessor = accessor;
    targets.times = tr.times;
    return true;
  }

  bool read_keys(Track& tr, const Channel& ch, Targets& targets) {
    if (io::accessor_components(doc, ch.in_acc) != 1)
      return problem(true, "sampler input accessor " + std::to_string(ch.in_acc) + " is not SCALAR"), false;
    if (!read_times(tr, ch.in_acc, targets)) return false;
    const size_t n = tr.times.size();
    const bool cubic = tr.interpolation == Interpolation::CubicSpline;
    if (cubic && n < 2) return problem(true, "CUBICSPLINE needs at least 2 keys"), false;

    const int out_components = io::accessor_components(doc, ch.out_acc);
    const uint64_t out_count = uint64_t(io::accessor_count(doc, ch.out_acc));
    const int width = key_width(tr, ch, n, out_components, out_count);
    if (width == 0) return false;
    const int expected_components = tr.path == Path::Weights ? 1 : tr.path == Path::Pointer ? out_components : width;
    if (ch.drives_node >= 0) {
      // A node pointer must carry what the node's own channel would.
      const int want = ch.drives == Path::Rotation ? 4 : ch.drives == Path::Weights ? morph_target_count(doc, ch.drives_node) : 3;
      if (width != want)
        return problem(true, "pointer " + tr.pointer + " has " + std::to_string(width) + " values per key, " +
                                 path_name(ch.drives) + " needs " + std::to_string(want)),
               false;
    }
    if (out_components != expected_components)
      return problem(true, "output accessor " + std::to_string(ch.out_acc) + " has " + std::to_string(out_components) +
                               " components per element, " + ch.path + " needs " + std::to_string(expected_components)),
             false;
    const uint64_t per_key = uint64_t(cubic ? 3 : 1) *
                             (tr.path == Path::Weights ? width : tr.path == Path::Pointer ? width / out_components : 1);
    if (out_count != per_key * n)
      return problem(true, "output accessor " + std::to_string(ch.out_acc) + " has " + std::to_string(out_count) +
                               " elements; " + std::to_string(n) + " keys need " + std::to_string(per_key * n) +
                               (cubic ? " (3 per key for CUBICSPLINE)" : "") +
                               (tr.path == Path::Weights ? " (" + std::to_string(width) + " morph targets per key)" : "")),
             false;
    Floats raw = accessor_floats(doc, ch.out_acc);
    if (!math::all_finite(raw))
      for (size_t i = 0; i < raw.size(); ++i)
        if (!std::isfinite(raw[i]))
          return problem(true, "output value " + std::to_string(i) + " of accessor " + std::to_string(ch.out_acc) +
                                   " is not finite"),
                 false;
    tr.width = width;
    raw.mark_checked();  // finite
    if (!cubic) {
      tr.values = std::move(raw);
      return true;
    }
    // glTF stores per key: in-tangent, value, out-tangent, each `width` floats.
    const size_t w = size_t(width);
    std::vector<float> in(n * w), values(n * w), out(n * w);
    for (size_t k = 0; k < n; ++k)
      for (size_t c = 0; c < w; ++c) {
        in[k * w + c] = raw[(3 * k + 0) * w + c];
        values[k * w + c] = raw[(3 * k + 1) * w + c];
        out[k * w + c] = raw[(3 * k + 2) * w + c];
      }
    tr.in_tangents = std::move(in);
    tr.values = std::move(values);
    tr.out_tangents = std::move(out);
    return true;
  }

  // Fills *out and sets `read` when the channel reads without error.
  bool read = false;
  void read_channel(const Json& anim, const Json& channel, int animation, Targets& targets, Track* out) {
    Track tr;
    tr.animation = animation;
    Channel ch;
    if (!read_target(channel, targets, tr, ch) || !read_sampler(anim, channel, tr, ch) || !read_keys(tr, ch, targets)) return;
    // From here on a node pointer is the node channel it stands for (the pointer string stays).
    if (ch.drives_node >= 0) {
      tr.node = ch.drives_node;
      tr.path = ch.drives;
      tr.property.resolved = true;
      tr.property.property = std::string("/nodes/{}/") + path_name(ch.drives);
      tr.property.target = "nodes[" + std::to_string(tr.node) + "]";
      tr.property.type = ch.drives == Path::Rotation ? PointerType::Float4 : ch.drives == Path::Weights ? PointerType::FloatArray
                                                                                                      : PointerType::Float3;
      tr.property.components = tr.property.type == PointerType::FloatArray ? 1 : tr.width;
      tr.property.array_length = ch.drives == Path::Weights ? tr.width : 0;
    } else if (tr.path == Path::Pointer) {
      if (tr.property.resolved)
        if (std::string why = check_pointer_output(tr.property, ch.out_type, ch.out_normalized,
                                                   io::accessor_components(doc, ch.out_acc), tr.width, tr.interpolation);
            !why.empty())
          tr.property.resolved = false, tr.property.problem = why;
      if (!tr.property.resolved) problem(false, "pointer " + tr.pointer + " " + tr.property.problem + "; left as it was");
    }
    if (tr.path == Path::Rotation) normalize_rotations(tr);
    if (failed) return;
    *out = std::move(tr);
    read = true;
  }

  // glTF expects unit quaternions; players normalize. Keys within 1e-6 of unit length are kept
  // bit for bit (so a frame on a key reproduces it); further ones are normalized, with a warning
  // past the validator's threshold.
  void normalize_rotations(Track& tr) {
    // Unit keys (the usual case) are left alone after a float screen or, where it doubts, one pass
    // over squared lengths: |len - 1| <= 1e-6 holds when |len^2 - 1| <= 2e-6 (to first order, and
    // safely inside it here).
    if (unit_in_float(tr.values.data(), tr.key_count())) return;
    double worst_sq = 0;
    const float* v = tr.values.data();
    for (size_t k = 0; k < tr.key_count(); ++k, v += 4) {
      double len2 = double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2] + double(v[3]) * v[3];
      worst_sq = std::max(worst_sq, std::fabs(len2 - 1.0));
    }
    if (worst_sq <= 1.9e-6) return;
    size_t worst = 0;
    double worst_dev = 0;
    const std::span<float> keys = tr.values.edit();  // normalized ones are the track's own
    for (size_t k = 0; k < tr.key_count(); ++k) {
      float* q = keys.data() + 4 * k;
      double len = std::sqrt(double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]);
      if (len < 1e-6) return problem(true, "rotation key " + std::to_string(k) + " has zero length");
      double dev = std::fabs(len - 1.0);
      if (dev > worst_dev) { worst_dev = dev; worst = k; }
      if (dev > 1e-6)
        for (int c = 0; c < 4; ++c) q[c] = float(q[c] / len);
    }
    if (worst_dev > 0.00769)
      problem(false, "rotation keys are not unit length (key " + std::to_string(worst) + " is off by " + fmt(worst_dev) +
                         "); normalized");
  }
};

}  // namespace

int morph_target_count(const io::Document& doc, int node) {
  const Json* nodes = member(doc.json, "nodes");
  if (!nodes || !nodes->is_array() || node < 0 || size_t(node) >= nodes->size()) return 0;
  const Json* mesh = member((*nodes)[node], "mesh");
  const Json* meshes = member(doc.json, "meshes");
  if (!mesh || !mesh->is_number_unsigned() || !meshes || !meshes->is_array() || mesh->get<size_t>() >= meshes->size()) return 0;
  const Json* prims = member((*meshes)[mesh->get<size_t>()], "primitives");
  int count = 0;
  if (prims && prims->is_array())
    for (const Json& p : *prims)
      if (const Json* t = member(p, "targets"); t && t->is_array()) count = std::max(count, int(t->size()));
  return count;
}

std::string animation_place(int a, const std::string& name) {
  return "animations[" + std::to_string(a) + "]" + (name.empty() ? "" : " \"" + name + "\"");
}

bool parse_node_pointer(const std::string& p, int* node, Path* path) {
  if (p.rfind("/nodes/", 0) != 0) return false;
  const char* begin = p.data() + 7;
  const char* end = p.data() + p.size();
  int n = -1;
  auto [rest, ec] = std::from_chars(begin, end, n);
  if (ec != std::errc() || rest == begin || n < 0 || rest == end || *rest != '/') return false;
  const std::string_view prop(rest + 1, end);
  if (prop == "translation") *path = Path::Translation;
  else if (prop == "rotation") *path = Path::Rotation;
  else if (prop == "scale") *path = Path::Scale;
  else if (prop == "weights") *path = Path::Weights;
  else return false;
  *node = n;
  return true;
}

std::string error_list(const std::vector<std::string>& errors) {
  std::string msg = errors.empty() ? "" : errors.front();
  for (size_t i = 1; i < errors.size() && i < 10; ++i) msg += "\n  " + errors[i];
  if (errors.size() > 10) msg += "\n  ... and " + std::to_string(errors.size() - 10) + " more";
  return msg;
}

std::vector<std::string> check_problems(const std::vector<Problem>& problems) {
  std::vector<std::string> errors, warnings;
  for (const Problem& p : problems) (p.error ? errors : warnings).push_back(p.message);
  if (!errors.empty()) throw io::Error(error_list(errors));
  return warnings;
}

std::vector<int> select_animations(const std::vector<std::string>& names, const std::vector<std::string>& selectors,
                                   const std::string& file) {
  const size_t count = names.size();
  std::vector<char> picked(count, selectors.empty());
  for (const std::string& sel : selectors) {
    bool found = false;
    for (size_t a = 0; a < count; ++a)
      if (names[a] == sel) picked[a] = 1, found = true;
    if (!found && !sel.empty() && sel.size() < 10 && sel.find_first_not_of("0123456789") == std::string::npos) {
      const size_t i = std::stoul(sel);
      if (i < count) picked[i] = 1, found = true;
    }
    if (found) continue;
    std::string list;
    for (size_t a = 0; a < count && a < 20; ++a) list += (a ? ", " : "") + std::to_string(a) + " \"" + names[a] + "\"";
    if (count > 20) list += ", ...";
    throw io::UsageError(file + ": --animation " + sel + ": no animation has that name or index" +
                         (count ? " (the file has " + list + ")" : " (the file has no animations)"));
  }
  std::vector<int> out;
  for (size_t a = 0; a < count; ++a)
    if (picked[a]) out.push_back(int(a));
  return out;
}

std::vector<ClipOutline> outline_animations(const io::Document& doc) {
  std::vector<ClipOutline> out;
  const Json* anims = member(doc.json, "animations");
  if (!anims) return out;
  if (!anims->is_array()) io::fail(io::display_name(doc), "animations", "not an array");
  std::map<int, std::pair<float, float>> input_range;  // per input accessor: first and last time
  for (size_t a = 0; a < anims->size(); ++a) {
    const Json& anim = (*anims)[a];
    ClipOutline clip;
    clip.index = int(a);
    clip.name = io::get_string(anim, "name");
    const Json* channels = member(anim, "channels");
    const Json* samplers = member(anim, "samplers");
    const size_t n_samplers = samplers && samplers->is_array() ? samplers->size() : 0;
    if (channels && channels->is_array())
      for (const Json& ch : *channels) {
        ChannelOutline c;
        const Json* target = member(ch, "target");
        const Json* node = target ? member(*target, "node") : nullptr;
        c.path = target ? io::get_string(*target, "path") : "";
        if (node && node->is_number_unsigned() && node->get<uint64_t>() <= uint64_t(INT32_MAX)) c.node = node->get<int>();
        const Json* s = member(ch, "sampler");
        if (s && s->is_number_unsigned() && s->get<uint64_t>() < n_samplers) c.sampler = s->get<int>();
        const Json* smp = c.sampler >= 0 ? &(*samplers)[size_t(c.sampler)] : nullptr;
        c.interpolation = smp ? io::get_string(*smp, "interpolation", "LINEAR") : "";
        if (c.interpolation.empty()) c.interpolation = "LINEAR";
        clip.channels.push_back(c);
        // The clip's range: inputs of channels that drive something.
        const Json* in = smp ? member(*smp, "input") : nullptr;
        if (!in || !in->is_number_unsigned() || (!node && c.path != "pointer")) continue;
        const int acc = in->get<int>();
        auto it = input_range.find(acc);
        if (it == input_range.end()) {
          const Floats t = accessor_floats(doc, acc);
          if (t.empty()) continue;
          it = input_range.emplace(acc, std::make_pair(t.front(), t.back())).first;
        }
        clip.start = clip.has_times ? std::min(clip.start, double(it->second.first)) : it->second.first;
        clip.end = clip.has_times ? std::max(clip.end, double(it->second.second)) : it->second.second;
        clip.has_times = true;
      }
    out.push_back(std::move(clip));
  }
  return out;
}

bool read_track(const io::Document& doc, int animation, int channel, Targets* targets, Track* out,
                std::vector<Problem>* problems) {
  const Json& anim = doc.json["animations"][size_t(animation)];
  const Json& channels = anim["channels"];
  Reader r{doc, *problems, animation_place(animation, io::get_string(anim, "name")) + " channels[" + std::to_string(channel) + "]"};
  r.read_channel(anim, channels[size_t(channel)], animation, *targets, out);
  if (r.read) out->channel = channel;
  return r.read;
}

Animations read_animations(const io::Document& doc) {
  Animations out;
  const Json* anims = member(doc.json, "animations");
  if (!anims) return out;
  const std::string file = io::display_name(doc);
  if (!anims->is_array()) io::fail(file, "animations", "not an array");
  for (size_t a = 0; a < anims->size(); ++a) {
    const Json& anim = (*anims)[a];
    Clip clip;
    clip.index = int(a);
    clip.name = io::get_string(anim, "name");
    const Json* channels = member(anim, "channels");
    if (!channels || !channels->is_array()) {
      out.problems.push_back({true, io::where(file, animation_place(int(a), clip.name), "has no channels array")});
      out.clips.push_back(std::move(clip));
      continue;
    }
    Targets targets;
    for (size_t c = 0; c < channels->size(); ++c) {
      Track t;
      if (read_track(doc, int(a), int(c), &targets, &t, &out.problems)) clip.tracks.push_back(std::move(t));
    }
    bool first = true;
    for (const Track& t : clip.tracks) {
      clip.start = first ? t.times.front() : std::min(clip.start, t.times.front());
      clip.end = first ? t.times.back() : std::max(clip.end, t.times.back());
      first = false;
    }
    out.clips.push_back(std::move(clip));
  }
  return out;
}

}  // namespace anim
