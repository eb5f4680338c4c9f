// The tinygltf implementation, compiled once for the rig stage with the options of
// rig/gltf_model.hpp.
#define TINYGLTF_IMPLEMENTATION
#include "rig/gltf_model.hpp"
