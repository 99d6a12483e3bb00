// gltf-bake: one executable, one subcommand per file in src/cli/ (cli::run in app.cpp).
#include "cli/command.h"

int main(int argc, char** argv) { return cli::run(argc, argv); }
