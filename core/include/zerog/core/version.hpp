#pragma once

namespace zerog {
/// The program version written into every output file.
const char* version();
}  // namespace zerog
