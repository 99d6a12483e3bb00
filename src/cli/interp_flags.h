#pragma once
// The interpolation flags that bake, render and sample share, defined once so every command
// spells, documents and checks them the same way (docs/cli-bake.md describes each).
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "anim/curves.h"

namespace cli {

struct InterpFlags {
  std::string interp = "auto";  // every path; the per-path flags override it
  std::string translation, rotation, scale, weights;  // "" = as --interp
  float tension = 0, continuity = 0, bias = 0;
  double handle = 1.0;
  std::string euler_order = "xyz";
  std::string euler_curve = "linear";
  std::string ends = "extrapolate";
  std::string loop = "auto";
  double loop_period = 0;
};

// Adds --interp, --translation, --rotation, --scale, --weights, --tension, --continuity, --bias,
// --handle, --euler-order, --euler-curve, --ends, --loop and --loop-period to cmd.
void add_interp_flags(CLI::App* cmd, InterpFlags* flags);

// The settings the flags ask for. Throws cli::UsageError naming the flag for a mode that does not
// apply to its path (bezier-sphere on translation), an unknown Euler order, and the like.
anim::CurveSettings curve_settings(const InterpFlags& flags);

// "auto, step, linear, ..." for help texts and messages, and the same names as a list.
std::string mode_list();
std::vector<std::string> mode_names();

}  // namespace cli
