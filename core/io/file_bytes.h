// Whole-file reads and writes for the command-line tools, benchmarks and tests (the server
// writes through its store, atomically).
#pragma once

#include <string>

namespace md {

bool read_file_bytes(const std::string& path, std::string& out);           // false if unreadable
bool write_file_bytes(const std::string& path, const std::string& bytes);  // false on any failure

}  // namespace md
