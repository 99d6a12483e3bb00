// Mode names, refusals, and the guarantees every mode keeps: keys exactly, clamping, unit length.
#include <cmath>
#include <cstring>

#include "interp_util.h"

using namespace itest;

TEST(InterpNames, EveryModeRoundTripsItsSpelling) {
  const char* spelled[] = {"step",           "linear",      "slerp",         "finite-difference",
                           "cardinal",       "catmull-rom", "kochanek-bartels", "cubicspline",
                           "bezier-sphere",  "euler"};
  ASSERT_EQ(interp::all_modes().size(), std::size(spelled));
  for (size_t i = 0; i < std::size(spelled); ++i) {
    Mode m;
    ASSERT_TRUE(interp::parse_mode(spelled[i], &m)) << spelled[i];
    EXPECT_EQ(m, interp::all_modes()[i]);
    EXPECT_STREQ(interp::mode_name(m), spelled[i]);
  }
  Mode m;
  EXPECT_FALSE(interp::parse_mode("Linear", &m));
  EXPECT_FALSE(interp::parse_mode("catmullrom", &m));
  EXPECT_FALSE(interp::parse_mode("", &m));
}

TEST(InterpRefusals, SayWhy) {
  Track v = vector_track(4, 3, 1);
  interp::Curve c;
  EXPECT_EQ(interp::build_curve(v.keys(), Mode::BezierSphere, {}, &c), "bezier-sphere applies to rotations only");
  EXPECT_EQ(interp::build_curve(v.keys(), Mode::Euler, {}, &c), "euler applies to rotations only");
  EXPECT_NE(interp::build_curve(v.keys(), Mode::Slerp, {}, &c).find("rotations only"), std::string::npos);
  EXPECT_EQ(interp::build_curve(v.keys(), Mode::CubicSpline, {}, &c),
            "cubicspline needs CUBICSPLINE keys (in- and out-tangents)");
  Options loop;
  loop.loop = true;
  EXPECT_EQ(interp::build_curve(v.keys(), Mode::Linear, loop, &c),
            "loop needs a period when the last key differs from the first");
  loop.period = v.times.back() - v.times.front();
  EXPECT_NE(interp::build_curve(v.keys(), Mode::Linear, loop, &c).find("must exceed the key range"), std::string::npos);
  Options bad;
  bad.tension = 1.5f;
  EXPECT_NE(interp::build_curve(v.keys(), Mode::Cardinal, bad, &c), "");
  Track unsorted = v;
  unsorted.times[2] = unsorted.times[1];
  EXPECT_NE(interp::build_curve(unsorted.keys(), Mode::Linear, {}, &c).find("increase"), std::string::npos);
  Track short_values = v;
  short_values.values.pop_back();
  EXPECT_NE(interp::build_curve(short_values.keys(), Mode::Linear, {}, &c), "");
  Track zero_q = rotation_track(3, 2);
  std::fill(zero_q.values.begin() + 4, zero_q.values.begin() + 8, 0.0f);
  EXPECT_NE(interp::build_curve(zero_q.keys(), Mode::Linear, {}, &c).find("zero quaternion"), std::string::npos);
  Track empty;
  EXPECT_EQ(interp::build_curve(empty.keys(), Mode::Linear, {}, &c), "no keys");
}

TEST(InterpJob, ValidateRejectsBadSpans) {
  Track v = vector_track(4, 3, 1);
  interp::Curve c = build(v, Mode::Linear);
  std::vector<double> times = {0.5, 0.4};
  std::vector<float> out(6), small(5);
  interp::SampleJob job;
  EXPECT_FALSE(job.validate());  // no curve
  job.curve = &c;
  job.times = times;
  job.values = out;
  EXPECT_FALSE(job.validate());  // unsorted
  times = {0.4, 0.5};
  EXPECT_TRUE(job.validate());
  job.values = small;
  EXPECT_FALSE(job.run());
  job.values = out;
  job.derivatives = small;
  EXPECT_FALSE(job.validate());
  // A non-finite time, or one before the time ahead of it, anywhere in a batch (batches of 1 to
  // 11 times: every position of a block of four and of the tail after it).
  job.derivatives = {};
  for (size_t n = 1; n <= 11; ++n) {
    std::vector<double> many(n);
    for (size_t k = 0; k < n; ++k) many[k] = 0.1 * double(k / 2);  // pairs of equal times
    std::vector<float> many_out(n * 3);
    job.times = many;
    job.values = many_out;
    EXPECT_TRUE(job.validate()) << n;
    for (size_t at = 0; at < n; ++at) {
      std::vector<double> t = many;
      for (double bad : {std::nan(""), double(INFINITY), -double(INFINITY)}) {
        t[at] = bad;
        job.times = t;
        EXPECT_FALSE(job.validate()) << bad << " at " << at << " of " << n;
      }
      if (at == 0) continue;
      t = many;
      t[at] = many[at - 1] - 0.05;  // before the time ahead of it
      job.times = t;
      EXPECT_FALSE(job.validate()) << "unsorted at " << at << " of " << n;
    }
  }
}

// Every mode on every kind of value returns the key bit for bit at the key's time (rotations:
// or its exact negation, the same rotation), and clamps outside the key range.
static void expect_keys_exact(const Track& t, Mode m, const Options& o, bool allow_negation) {
  interp::Curve c = build(t, m, o);
  std::vector<double> times;
  for (float k : t.times) times.push_back(k);
  const std::vector<float> v = sample(c, times);
  const int w = t.width;
  for (size_t k = 0; k < t.count(); ++k) {
    const float* got = v.data() + k * w;
    const float* key = t.values.data() + k * w;
    bool same = std::memcmp(got, key, sizeof(float) * w) == 0;
    if (!same && allow_negation) {
      same = true;
      for (int i = 0; i < w; ++i) same = same && got[i] == -key[i];
    }
    EXPECT_TRUE(same) << interp::mode_name(m) << " key " << k << " got " << got[0] << " want " << key[0];
  }
  const std::vector<float> before = at(c, t.times.front() - 5.0), after = at(c, t.times.back() + 5.0);
  const std::vector<float> first = at(c, t.times.front()), last = at(c, t.times.back());
  EXPECT_EQ(before, first) << interp::mode_name(m);
  EXPECT_EQ(after, last) << interp::mode_name(m);
}

TEST(InterpKeys, VectorModesPassThroughKeysExactly) {
  for (int width : {1, 3, 4, 7}) {
    const Track t = vector_track(9, width, 10 + width);
    for (Mode m : vector_modes()) expect_keys_exact(t, m, {}, false);
    Options kb;
    kb.tension = 0.3f;
    kb.continuity = -0.6f;
    kb.bias = 0.4f;
    expect_keys_exact(t, Mode::KochanekBartels, kb, false);
    Track cs = t;
    Rng r(99);
    for (size_t i = 0; i < t.values.size(); ++i) {
      cs.in.push_back(float(r.range(-1, 1)));
      cs.out.push_back(float(r.range(-1, 1)));
    }
    expect_keys_exact(cs, Mode::CubicSpline, {}, false);
  }
}

TEST(InterpKeys, RotationModesPassThroughKeysExactly) {
  const Track t = rotation_track(12, 5);
  for (Mode m : rotation_modes()) expect_keys_exact(t, m, {}, m != Mode::Step);
  Options o;
  o.euler_curve = Mode::CatmullRom;
  ASSERT_TRUE(math::parse_euler_order("YXZ", &o.euler_order));
  expect_keys_exact(t, Mode::Euler, o, true);
  o.handle = 1.0 / 3;
  expect_keys_exact(t, Mode::BezierSphere, o, true);
}

TEST(InterpKeys, LoopedAndZeroSlopeCurvesKeepKeysToo) {
  const Track v = vector_track(7, 3, 12), q = rotation_track(7, 13);
  Options loop;
  loop.loop = true;
  loop.period = double(v.times.back()) - v.times.front() + 0.4;
  Options flat;
  flat.ends = interp::Ends::ZeroSlope;
  for (Mode m : vector_modes()) {
    interp::Curve c = build(v, m, loop);
    std::vector<double> times(v.times.begin(), v.times.end());
    const std::vector<float> got = sample(c, times);
    EXPECT_EQ(got, v.values) << interp::mode_name(m);
    interp::Curve z = build(v, m, flat);
    EXPECT_EQ(sample(z, times), v.values) << interp::mode_name(m);
  }
  Options qloop = loop;
  qloop.period = double(q.times.back()) - q.times.front() + 0.4;
  for (Mode m : rotation_modes()) {
    interp::Curve c = build(q, m, qloop);
    std::vector<double> times(q.times.begin(), q.times.end());
    const std::vector<float> got = sample(c, times);
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(std::abs(got[i]), std::abs(q.values[i])) << interp::mode_name(m);
  }
}

// Keys::borrow: the curve reads the caller's floats in place and copies them only to change a key
// (a rotation's sign, a loop's closing key), so it plays exactly as a curve of copied keys and
// never writes the caller's floats.
TEST(InterpKeys, BorrowedKeysPlayAsCopiedOnesAndAreNeverWritten) {
  Track flips = rotation_track(40, 21);  // 30% of its keys on the other hemisphere
  Track smooth = flips;                   // the same rotations, each on its predecessor's hemisphere
  for (size_t k = 1; k < smooth.count(); ++k) {
    float* q = &smooth.values[k * 4];
    const float* p = q - 4;
    if (q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] * p[3] < 0)
      for (int c = 0; c < 4; ++c) q[c] = -q[c];
  }
  const Track v = vector_track(30, 3, 22);
  Options loop;
  loop.loop = true;
  loop.period = double(v.times.back()) - v.times.front() + 0.25;
  struct Case {
    const Track* track;
    std::vector<Mode> modes;
    Options options;
    bool copies;  // whether the curve must own its keys
  };
  const Case cases[] = {{&flips, {Mode::Linear, Mode::CatmullRom, Mode::BezierSphere}, {}, true},
                        {&smooth, {Mode::Linear, Mode::CatmullRom, Mode::BezierSphere}, {}, false},
                        {&v, vector_modes(), {}, false},
                        {&v, {Mode::Linear, Mode::CatmullRom}, loop, true}};
  for (const Case& k : cases) {
    const Track& t = *k.track;
    const std::vector<float> before = t.values;
    std::vector<double> times;
    for (double u = t.times.front() - 0.1; u < t.times.back() + 0.1; u += 0.0137) times.push_back(u);
    for (Mode m : k.modes) {
      interp::Keys keys = t.keys();
      keys.borrow = true;
      interp::Curve borrowed;
      ASSERT_EQ(interp::build_curve(keys, m, k.options, &borrowed), "") << interp::mode_name(m);
      const interp::Curve copied = build(t, m, k.options);
      EXPECT_EQ(sample(borrowed, times), sample(copied, times)) << interp::mode_name(m);
      EXPECT_EQ(borrowed.keys.data() != t.values.data(), k.copies) << interp::mode_name(m);
      EXPECT_EQ(t.values, before) << interp::mode_name(m);
    }
  }
}

TEST(InterpKeys, SingleKeyIsConstant) {
  Track t = vector_track(1, 3, 4);
  Options loop, loop_period;
  loop.loop = loop_period.loop = true;
  loop_period.period = 2;
  for (auto [m, o] : std::vector<std::pair<Mode, Options>>{{Mode::Step, {}}, {Mode::Linear, {}}, {Mode::CatmullRom, {}},
                                                           {Mode::KochanekBartels, {}}, {Mode::Linear, loop},
                                                           {Mode::CatmullRom, loop_period}}) {
    interp::Curve c = build(t, m, o);
    std::vector<float> d;
    const std::vector<float> v = sample(c, {-1.0, 0.25, 3.0}, &d);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(v[i * 3 + k], t.values[k]);
        EXPECT_EQ(d[i * 3 + k], 0.0f);
      }
  }
}

TEST(InterpRotation, EveryRotationModeStaysUnitLength) {
  const Track t = rotation_track(10, 6, 2.5);
  for (Mode m : rotation_modes()) {
    interp::Curve c = build(t, m);
    std::vector<double> times;
    for (double x = t.times.front(); x < t.times.back(); x += 0.0037) times.push_back(x);
    const std::vector<float> v = sample(c, times);
    double worst = 0;
    for (size_t i = 0; i < times.size(); ++i) worst = std::max(worst, std::abs(glm::length(q4(v, i)) - 1));
    EXPECT_LT(worst, 1e-6) << interp::mode_name(m);
  }
}

TEST(InterpRotation, SlerpIsExactAndShortest) {
  // Pairs with every kind of angle, including the far side of the sphere (dot < 0).
  Rng r(7);
  double worst = 0;
  for (int pair = 0; pair < 200; ++pair) {
    Track t;
    t.kind = Kind::Rotation;
    t.width = 4;
    t.times = {0.5f, 1.75f};
    const glm::dvec4 a = axis_angle({r.range(-1, 1), r.range(-1, 1), r.range(-1, 1)}, r.range(-3, 3));
    const glm::dvec4 b = axis_angle({r.range(-1, 1), r.range(-1, 1), r.range(-1, 1)}, r.range(-6, 6));
    for (int i = 0; i < 4; ++i) t.values.push_back(float(a[i]));
    for (int i = 0; i < 4; ++i) t.values.push_back(float(b[i]));
    interp::Curve c = build(t, Mode::Linear);
    const glm::dvec4 fa = q4(t.values, 0), fb = q4(t.values, 1);
    for (int k = 0; k <= 40; ++k) {
      const double u = k / 40.0;
      const glm::dvec4 got = q4(at(c, 0.5 + 1.25 * u));
      const glm::dvec4 want = ref_slerp(glm::normalize(fa), glm::normalize(fb), u, true);
      worst = std::max(worst, glm::length(got - want));
    }
    // The short way: the rotation angle from a to the midpoint is half of a to b's short angle.
    const glm::dvec4 mid = q4(at(c, 0.5 + 0.625));
    const double full = std::acos(std::min(1.0, std::abs(glm::dot(glm::normalize(fa), glm::normalize(fb)))));
    const double half = std::acos(std::min(1.0, std::abs(glm::dot(glm::normalize(fa), mid))));
    EXPECT_NEAR(half, full / 2, 1e-5);
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(InterpRotation, SlerpIsExactOnEveryArcLength) {
  // Arcs (half the rotation angle) around the lengths where the evaluation changes series.
  for (double omega : {1e-4, 0.03, 0.0624, 0.0626, 0.2, 0.499, 0.501, 1.0, 1.4, 1.5707}) {
    const glm::dvec4 a = axis_angle({0.2, 0.9, -0.4}, 0.7);
    // b = a rotated by 2 omega about another axis: the arc between them is omega.
    const glm::dvec4 d = axis_angle({-0.5, 0.1, 0.8}, 2 * omega);
    const glm::dvec3 dv(d), av(a);
    const glm::dvec4 b(d.w * av + a.w * dv + glm::cross(dv, av), d.w * a.w - glm::dot(dv, av));
    Track t;
    t.kind = Kind::Rotation;
    t.width = 4;
    t.times = {0, 1};
    for (int i = 0; i < 4; ++i) t.values.push_back(float(a[i]));
    for (int i = 0; i < 4; ++i) t.values.push_back(float(b[i]));
    interp::Curve c = build(t, Mode::Slerp);
    double worst = 0;
    for (int k = 0; k <= 64; ++k) {
      const double u = k / 64.0;
      const glm::dvec4 want = ref_slerp(glm::normalize(q4(t.values, 0)), glm::normalize(q4(t.values, 1)), u, true);
      worst = std::max(worst, glm::length(q4(at(c, u)) - want));
    }
    EXPECT_LT(worst, 2.5e-7) << "omega " << omega;  // float rounding of the output
  }
}

TEST(InterpRotation, SlerpCopesWithNearlyEqualAndOppositeKeys) {
  const glm::dvec4 a = axis_angle({0.3, -0.5, 0.8}, 1.1);
  const glm::dvec4 tiny = axis_angle({1, 2, 3}, 2e-6);
  // tiny * a
  const glm::dvec3 dv(tiny), av(a);
  const glm::dvec4 b(tiny.w * av + a.w * dv + glm::cross(dv, av), tiny.w * a.w - glm::dot(dv, av));
  for (const glm::dvec4& other : {a, b, -a, -b}) {
    Track t;
    t.kind = Kind::Rotation;
    t.width = 4;
    t.times = {0, 1};
    for (int i = 0; i < 4; ++i) t.values.push_back(float(a[i]));
    for (int i = 0; i < 4; ++i) t.values.push_back(float(other[i]));
    interp::Curve c = build(t, Mode::Slerp);
    for (double u : {0.1, 0.5, 0.9}) {
      const glm::dvec4 got = q4(at(c, u));
      EXPECT_TRUE(std::isfinite(got.x) && std::isfinite(got.w));
      EXPECT_NEAR(glm::length(got), 1.0, 1e-6);
      EXPECT_LT(rot_dist(got, a), 3e-6);  // between two keys 2e-6 rad apart (or equal)
      EXPECT_GT(glm::dot(got, a), 0.0);   // continuous from the first key, not flipped
    }
  }
}

TEST(InterpStep, HoldsEachKey) {
  const Track t = vector_track(5, 2, 3);
  interp::Curve c = build(t, Mode::Step);
  for (size_t k = 0; k + 1 < t.count(); ++k) {
    const double mid = 0.5 * (double(t.times[k]) + t.times[k + 1]);
    const double just_before = std::nextafter(double(t.times[k + 1]), 0.0);
    for (double x : {mid, just_before}) {
      std::vector<float> d;
      const std::vector<float> v = at(c, x, &d);
      EXPECT_EQ(v[0], t.values[k * 2]);
      EXPECT_EQ(v[1], t.values[k * 2 + 1]);
      EXPECT_EQ(d[0], 0.0f);
    }
  }
}

TEST(InterpBatch, BatchEqualsOneByOne) {
  const Track t = rotation_track(20, 8);
  for (Mode m : rotation_modes()) {
    interp::Curve c = build(t, m);
    std::vector<double> times;
    for (double x = -0.5; x < t.times.back() + 0.5; x += 0.013) times.push_back(x);
    std::vector<float> d;
    const std::vector<float> v = sample(c, times, &d);
    for (size_t i = 0; i < times.size(); i += 7) {
      std::vector<float> d1;
      const std::vector<float> v1 = at(c, times[i], &d1);
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(v1[k], v[i * 4 + k]);
        EXPECT_EQ(d1[k], d[i * 4 + k]);
      }
    }
  }
}

// glTF allows CUBICSPLINE rotation keys q then -q (a full turn); with zero tangents the component
// curve passes through 0, where the result must still be a rotation, not NaN.
TEST(InterpRotation, CubicSplineThroughZeroStaysDefined) {
  itest::Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  t.times = {0, 1};
  t.values = {0, 0, 0, 1, 0, 0, 0, -1};
  t.in = t.out = std::vector<float>(8, 0.0f);
  interp::Curve c = itest::build(t, Mode::CubicSpline);
  std::vector<double> times;
  for (int i = 0; i <= 64; ++i) times.push_back(i / 64.0);
  std::vector<float> d;
  std::vector<float> v = itest::sample(c, times, &d);
  for (size_t i = 0; i < times.size(); ++i) {
    double len = 0;
    for (int k = 0; k < 4; ++k) {
      EXPECT_TRUE(std::isfinite(v[i * 4 + k]) && std::isfinite(d[i * 4 + k])) << times[i];
      len += double(v[i * 4 + k]) * v[i * 4 + k];
    }
    EXPECT_NEAR(len, 1.0, 1e-6) << times[i];
  }
}
