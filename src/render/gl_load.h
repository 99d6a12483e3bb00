#pragma once
// Filling render/gl.h's entry points, apart from gl.h so that context.cpp, which needs Mesa's own
// GL headers for OSMesa, can call it without the two sets of declarations meeting.
namespace render::gl {

// Resolves every entry point with resolve(name); returns "" or the name of the first one missing.
const char* load(void* (*resolve)(const char* name));

}  // namespace render::gl
