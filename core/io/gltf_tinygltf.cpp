// The one translation unit that compiles tinygltf (macros: see core/CMakeLists.txt).
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
