// libFuzzer target: the off reader (and what runs after it; see fuzz_mesh.h).
#include "fuzz_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  md::fuzz::exercise(data, size, md::MeshFormat::kOff);
  return 0;
}
