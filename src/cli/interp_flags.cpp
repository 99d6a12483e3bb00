#include "cli/interp_flags.h"

#include <cmath>

#include "cli/command.h"
#include "cli/common.h"

namespace cli {

namespace {

// "auto" (nullopt) or a mode; a rotation-only mode off rotations is the user's mistake, said so.
std::optional<interp::Mode> parse_path_mode(const std::string& flag, const std::string& text, bool rotation) {
  if (text == "auto") return std::nullopt;
  interp::Mode m;
  if (!interp::parse_mode(text, &m)) {
    check_choice(flag, text, mode_names());  // throws, with the nearest name
    throw UsageError(flag + " " + text + ": unknown mode");
  }
  if (interp::mode_is_rotation_only(m) && !rotation) {
    std::string hint = flag == "--interp" ? " (use --rotation " + text + ", or linear for every path)" : "";
    throw UsageError(flag + " " + text + ": " + text + " applies to rotations only" + hint);
  }
  return m;
}

void check_unit(const char* flag, double v) {
  if (!(v >= -1 && v <= 1)) throw UsageError(std::string(flag) + " must be in [-1, 1]");
}

}  // namespace

std::vector<std::string> mode_names() {
  std::vector<std::string> names{"auto"};
  for (interp::Mode m : interp::all_modes()) names.push_back(interp::mode_name(m));
  return names;
}

std::string mode_list() {
  std::string s = "auto";
  for (interp::Mode m : interp::all_modes()) s += std::string(", ") + interp::mode_name(m);
  return s;
}

void add_interp_flags(CLI::App* cmd, InterpFlags* f) {
  const std::string modes = mode_list();
  cmd->add_option("--interp", f->interp,
                  "Curve for every path: " + modes + ". auto keeps each sampler's own glTF interpolation")
      ->type_name("MODE")->default_str("auto")->group("Curves");
  cmd->add_option("--translation", f->translation, "Curve for translation channels (overrides --interp)")
      ->type_name("MODE")->group("Curves");
  cmd->add_option("--rotation", f->rotation,
                  "Curve for rotation channels; slerp, bezier-sphere and euler apply here only")
      ->type_name("MODE")->group("Curves");
  cmd->add_option("--scale", f->scale, "Curve for scale channels")->type_name("MODE")->group("Curves");
  cmd->add_option("--weights", f->weights, "Curve for morph weight channels")->type_name("MODE")->group("Curves");
  cmd->add_option("--tension", f->tension, "Cardinal and Kochanek-Bartels tension T in [-1, 1] (1: tight, -1: round)")
      ->type_name("T")->default_str("0")->group("Curves");
  cmd->add_option("--continuity", f->continuity, "Kochanek-Bartels continuity C in [-1, 1] (-1: corners, as linear)")
      ->type_name("C")->default_str("0")->group("Curves");
  cmd->add_option("--bias", f->bias, "Kochanek-Bartels bias B in [-1, 1] (1: follow the previous segment)")
      ->type_name("B")->default_str("0")->group("Curves");
  cmd->add_option("--handle", f->handle,
                  "bezier-sphere handle length as a fraction of the seed's arc, in [0, 1] (1/3: Catmull-Rom-like)")
      ->type_name("H")->default_str("1")->group("Curves");
  cmd->add_option("--euler-order", f->euler_order,
                  "euler mode: axis order, lower case extrinsic (xyz = world x, then y, then z), upper case intrinsic")
      ->type_name("ORDER")->default_str("xyz")->group("Curves");
  cmd->add_option("--euler-curve", f->euler_curve, "euler mode: the curve on the angles (step, linear or a Hermite mode)")
      ->type_name("MODE")->default_str("linear")->group("Curves");
  cmd->add_option("--ends", f->ends,
                  "Open curves' end tangents: extrapolate (slope of the end segment) or zero-slope")
      ->type_name("extrapolate|zero-slope")->default_str("extrapolate")->group("Curves");
  cmd->add_option("--loop", f->loop,
                  "auto: loop the tracks whose last key equals the first; on: loop all (tangents wrap, last frame = first); off")
      ->type_name("auto|on|off")->default_str("auto")->group("Curves");
  cmd->add_option("--loop-period", f->loop_period,
                  "Loop period in seconds for tracks lacking the closing key (implies --loop on)")
      ->type_name("SECONDS")->group("Curves");
}

anim::CurveSettings curve_settings(const InterpFlags& f) {
  anim::CurveSettings s;
  std::optional<interp::Mode> all = parse_path_mode("--interp", f.interp, false);
  auto pick = [&](const char* flag, const std::string& text, bool rotation) {
    return text.empty() ? all : parse_path_mode(flag, text, rotation);
  };
  s.translation = pick("--translation", f.translation, false);
  s.rotation = pick("--rotation", f.rotation, true);
  s.scale = pick("--scale", f.scale, false);
  s.weights = pick("--weights", f.weights, false);
  s.pointer = all;  // KHR_animation_pointer properties other than node TRS and weights

  check_unit("--tension", f.tension);
  check_unit("--continuity", f.continuity);
  check_unit("--bias", f.bias);
  if (!(f.handle >= 0 && f.handle <= 1)) throw UsageError("--handle must be in [0, 1]");
  s.options.tension = f.tension;
  s.options.continuity = f.continuity;
  s.options.bias = f.bias;
  s.options.handle = f.handle;
  if (!math::parse_euler_order(f.euler_order, &s.options.euler_order))
    throw UsageError("--euler-order " + f.euler_order +
                     ": not an axis order (three of x, y, z, no two neighbours equal: xyz, zyx, xzx, ...; upper case = intrinsic)");
  interp::Mode ec;
  if (!interp::parse_mode(f.euler_curve, &ec) || interp::mode_is_rotation_only(ec) || ec == interp::Mode::CubicSpline)
    check_choice("--euler-curve", f.euler_curve, {"step", "linear", "finite-difference", "cardinal", "catmull-rom", "kochanek-bartels"});
  s.options.euler_curve = ec;
  check_choice("--ends", f.ends, {"extrapolate", "zero-slope"});
  s.options.ends = f.ends == "zero-slope" ? interp::Ends::ZeroSlope : interp::Ends::Extrapolate;
  check_choice("--loop", f.loop, {"auto", "on", "off"});
  s.loop = f.loop == "on" ? anim::CurveSettings::Loop::On : f.loop == "off" ? anim::CurveSettings::Loop::Off : anim::CurveSettings::Loop::Auto;
  if (f.loop_period != 0) {
    if (!(f.loop_period > 0) || !std::isfinite(f.loop_period)) throw UsageError("--loop-period must be a positive number of seconds");
    if (s.loop == anim::CurveSettings::Loop::Off) throw UsageError("--loop-period conflicts with --loop off");
    s.loop = anim::CurveSettings::Loop::On;
    s.loop_period = f.loop_period;
  }
  return s;
}

}  // namespace cli
