#pragma once
// The GL entry points render/ calls, resolved at run time from libOSMesa when a context is made
// (render/context.cpp), so that the commands that never draw (inspect, bake, sample, diff) do not
// load Mesa and LLVM: about 50 MB resident and a noticeable part of a bake's start-up.
// Code calls glClear(...) as usual; the macros below turn it into the resolved pointer.
#include <GL/glcorearb.h>  // types and PFN...PROC typedefs only (no GL_GLEXT_PROTOTYPES)

#include "render/gl_load.h"

#define GB_GL_FUNCTIONS(X) \
  X(PFNGLACTIVETEXTUREPROC, glActiveTexture) \
  X(PFNGLATTACHSHADERPROC, glAttachShader) \
  X(PFNGLBINDBUFFERPROC, glBindBuffer) \
  X(PFNGLBINDFRAMEBUFFERPROC, glBindFramebuffer) \
  X(PFNGLBINDRENDERBUFFERPROC, glBindRenderbuffer) \
  X(PFNGLBINDTEXTUREPROC, glBindTexture) \
  X(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray) \
  X(PFNGLBLENDFUNCSEPARATEPROC, glBlendFuncSeparate) \
  X(PFNGLBLITFRAMEBUFFERPROC, glBlitFramebuffer) \
  X(PFNGLBUFFERDATAPROC, glBufferData) \
  X(PFNGLBUFFERSUBDATAPROC, glBufferSubData) \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, glCheckFramebufferStatus) \
  X(PFNGLCLEARPROC, glClear) \
  X(PFNGLCLEARCOLORPROC, glClearColor) \
  X(PFNGLCLEARDEPTHPROC, glClearDepth) \
  X(PFNGLCOMPILESHADERPROC, glCompileShader) \
  X(PFNGLCREATEPROGRAMPROC, glCreateProgram) \
  X(PFNGLCREATESHADERPROC, glCreateShader) \
  X(PFNGLCULLFACEPROC, glCullFace) \
  X(PFNGLDELETEBUFFERSPROC, glDeleteBuffers) \
  X(PFNGLDELETEFRAMEBUFFERSPROC, glDeleteFramebuffers) \
  X(PFNGLDELETEPROGRAMPROC, glDeleteProgram) \
  X(PFNGLDELETERENDERBUFFERSPROC, glDeleteRenderbuffers) \
  X(PFNGLDELETESHADERPROC, glDeleteShader) \
  X(PFNGLDELETETEXTURESPROC, glDeleteTextures) \
  X(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays) \
  X(PFNGLDEPTHFUNCPROC, glDepthFunc) \
  X(PFNGLDEPTHMASKPROC, glDepthMask) \
  X(PFNGLDISABLEPROC, glDisable) \
  X(PFNGLDRAWARRAYSPROC, glDrawArrays) \
  X(PFNGLDRAWELEMENTSPROC, glDrawElements) \
  X(PFNGLENABLEPROC, glEnable) \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray) \
  X(PFNGLFINISHPROC, glFinish) \
  X(PFNGLFLUSHPROC, glFlush) \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, glFramebufferRenderbuffer) \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, glFramebufferTexture2D) \
  X(PFNGLFRONTFACEPROC, glFrontFace) \
  X(PFNGLGENBUFFERSPROC, glGenBuffers) \
  X(PFNGLGENFRAMEBUFFERSPROC, glGenFramebuffers) \
  X(PFNGLGENRENDERBUFFERSPROC, glGenRenderbuffers) \
  X(PFNGLGENTEXTURESPROC, glGenTextures) \
  X(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays) \
  X(PFNGLGENERATEMIPMAPPROC, glGenerateMipmap) \
  X(PFNGLGETERRORPROC, glGetError) \
  X(PFNGLGETINTEGERVPROC, glGetIntegerv) \
  X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog) \
  X(PFNGLGETPROGRAMIVPROC, glGetProgramiv) \
  X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog) \
  X(PFNGLGETSHADERIVPROC, glGetShaderiv) \
  X(PFNGLGETSTRINGPROC, glGetString) \
  X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation) \
  X(PFNGLLINKPROGRAMPROC, glLinkProgram) \
  X(PFNGLPIXELSTOREIPROC, glPixelStorei) \
  X(PFNGLREADPIXELSPROC, glReadPixels) \
  X(PFNGLRENDERBUFFERSTORAGEPROC, glRenderbufferStorage) \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, glRenderbufferStorageMultisample) \
  X(PFNGLSHADERSOURCEPROC, glShaderSource) \
  X(PFNGLTEXIMAGE2DPROC, glTexImage2D) \
  X(PFNGLTEXIMAGE2DMULTISAMPLEPROC, glTexImage2DMultisample) \
  X(PFNGLTEXPARAMETERIPROC, glTexParameteri) \
  X(PFNGLUNIFORM1FPROC, glUniform1f) \
  X(PFNGLUNIFORM1IPROC, glUniform1i) \
  X(PFNGLUNIFORM2FPROC, glUniform2f) \
  X(PFNGLUNIFORM3FVPROC, glUniform3fv) \
  X(PFNGLUNIFORM4FPROC, glUniform4f) \
  X(PFNGLUNIFORM4FVPROC, glUniform4fv) \
  X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv) \
  X(PFNGLUSEPROGRAMPROC, glUseProgram) \
  X(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer) \
  X(PFNGLVIEWPORTPROC, glViewport)

namespace render::gl {
#define GB_GL_DECLARE(type, name) extern type name;
GB_GL_FUNCTIONS(GB_GL_DECLARE)
#undef GB_GL_DECLARE
}  // namespace render::gl

#include <string>

namespace render {
// Compiles and links a vertex and a fragment shader into *program. Returns "" or the GL log.
std::string link_program(const char* vertex, const char* fragment, GLuint* program);
}  // namespace render

#define glActiveTexture render::gl::glActiveTexture
#define glAttachShader render::gl::glAttachShader
#define glBindBuffer render::gl::glBindBuffer
#define glBindFramebuffer render::gl::glBindFramebuffer
#define glBindRenderbuffer render::gl::glBindRenderbuffer
#define glBindTexture render::gl::glBindTexture
#define glBindVertexArray render::gl::glBindVertexArray
#define glBlendFuncSeparate render::gl::glBlendFuncSeparate
#define glBlitFramebuffer render::gl::glBlitFramebuffer
#define glBufferData render::gl::glBufferData
#define glBufferSubData render::gl::glBufferSubData
#define glCheckFramebufferStatus render::gl::glCheckFramebufferStatus
#define glClear render::gl::glClear
#define glClearColor render::gl::glClearColor
#define glClearDepth render::gl::glClearDepth
#define glCompileShader render::gl::glCompileShader
#define glCreateProgram render::gl::glCreateProgram
#define glCreateShader render::gl::glCreateShader
#define glCullFace render::gl::glCullFace
#define glDeleteBuffers render::gl::glDeleteBuffers
#define glDeleteFramebuffers render::gl::glDeleteFramebuffers
#define glDeleteProgram render::gl::glDeleteProgram
#define glDeleteRenderbuffers render::gl::glDeleteRenderbuffers
#define glDeleteShader render::gl::glDeleteShader
#define glDeleteTextures render::gl::glDeleteTextures
#define glDeleteVertexArrays render::gl::glDeleteVertexArrays
#define glDepthFunc render::gl::glDepthFunc
#define glDepthMask render::gl::glDepthMask
#define glDisable render::gl::glDisable
#define glDrawArrays render::gl::glDrawArrays
#define glDrawElements render::gl::glDrawElements
#define glEnable render::gl::glEnable
#define glEnableVertexAttribArray render::gl::glEnableVertexAttribArray
#define glFinish render::gl::glFinish
#define glFlush render::gl::glFlush
#define glFramebufferRenderbuffer render::gl::glFramebufferRenderbuffer
#define glFramebufferTexture2D render::gl::glFramebufferTexture2D
#define glFrontFace render::gl::glFrontFace
#define glGenBuffers render::gl::glGenBuffers
#define glGenFramebuffers render::gl::glGenFramebuffers
#define glGenRenderbuffers render::gl::glGenRenderbuffers
#define glGenTextures render::gl::glGenTextures
#define glGenVertexArrays render::gl::glGenVertexArrays
#define glGenerateMipmap render::gl::glGenerateMipmap
#define glGetError render::gl::glGetError
#define glGetIntegerv render::gl::glGetIntegerv
#define glGetProgramInfoLog render::gl::glGetProgramInfoLog
#define glGetProgramiv render::gl::glGetProgramiv
#define glGetShaderInfoLog render::gl::glGetShaderInfoLog
#define glGetShaderiv render::gl::glGetShaderiv
#define glGetString render::gl::glGetString
#define glGetUniformLocation render::gl::glGetUniformLocation
#define glLinkProgram render::gl::glLinkProgram
#define glPixelStorei render::gl::glPixelStorei
#define glReadPixels render::gl::glReadPixels
#define glRenderbufferStorage render::gl::glRenderbufferStorage
#define glRenderbufferStorageMultisample render::gl::glRenderbufferStorageMultisample
#define glShaderSource render::gl::glShaderSource
#define glTexImage2D render::gl::glTexImage2D
#define glTexImage2DMultisample render::gl::glTexImage2DMultisample
#define glTexParameteri render::gl::glTexParameteri
#define glUniform1f render::gl::glUniform1f
#define glUniform1i render::gl::glUniform1i
#define glUniform2f render::gl::glUniform2f
#define glUniform3fv render::gl::glUniform3fv
#define glUniform4f render::gl::glUniform4f
#define glUniform4fv render::gl::glUniform4fv
#define glUniformMatrix4fv render::gl::glUniformMatrix4fv
#define glUseProgram render::gl::glUseProgram
#define glVertexAttribPointer render::gl::glVertexAttribPointer
#define glViewport render::gl::glViewport
