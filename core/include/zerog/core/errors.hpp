#pragma once
#include <stdexcept>

namespace zerog {

/// Bad input from the user (case file, --set, command line). The program exits with 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A well-formed request that could not be carried out (I/O failure, solver failure,
/// inelastic collapse). The program exits with 1.
class RuntimeFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A checkpoint or sampler state that fails its checksum or its validation on load (a full
/// disk, an interrupted copy, an edit). The run cannot resume from it but can restart from
/// its beginning: onset and sweep do so for their points; a single run exits with 1.
class DamagedCheckpoint : public RuntimeFailure {
 public:
  using RuntimeFailure::RuntimeFailure;
};

}  // namespace zerog
