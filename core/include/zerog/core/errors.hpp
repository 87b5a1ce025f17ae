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

}  // namespace zerog
