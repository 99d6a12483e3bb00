// The single translation unit that compiles tinygltf, with Draco decoding enabled.
// stb_image's implementation comes from Debian's libstb, so only the declarations are pulled in.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
