#pragma once
// The one place engine/ includes OpenGL. No loader: GL_GLEXT_PROTOTYPES and
// GLVND's libOpenGL dispatch to whichever context (GLX window or EGL
// headless) is current (docs/design.md, "OpenGL without a GPU").
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
