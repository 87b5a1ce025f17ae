#pragma once
// Raw binary fields of the checkpoint formats (checkpoint.hpp), shared by the engine, the
// sampler and the checkpoint files. A read never allocates more than the stream still holds,
// so a damaged length fails before it can take memory.
#include <cstdint>
#include <istream>
#include <ostream>
#include <vector>

namespace zerog::particles::binary {

template <typename T>
void write_raw(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <typename T>
void read_raw(std::istream& in, T& value) {
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
}

/// Bytes from the read position to the end of a seekable stream (0 once it has failed).
inline std::uint64_t bytes_left(std::istream& in) {
  const auto here = in.tellg();
  if (!in || here < 0) return 0;
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  return end > here ? static_cast<std::uint64_t>(end - here) : 0;
}

template <typename T>
void write_vector(std::ostream& out, const std::vector<T>& v) {
  write_raw(out, static_cast<std::uint64_t>(v.size()));
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}

/// Reads a vector written by write_vector that must hold exactly `size` elements; false
/// (nothing allocated) if its length is another or the stream holds fewer bytes.
template <typename T>
bool read_vector(std::istream& in, std::vector<T>& v, std::uint64_t size) {
  std::uint64_t stored = 0;
  read_raw(in, stored);
  if (!in || stored != size || size > bytes_left(in) / sizeof(T)) return false;
  v.resize(size);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(size * sizeof(T)));
  return static_cast<bool>(in);
}

}  // namespace zerog::particles::binary
