#pragma once
/// Typed errors thrown at the engine's boundaries. Every message names the bad field and
/// its value, so that a caller (CLI, RPC servicer) can pass it on verbatim.
#include <stdexcept>
#include <string>

namespace pose {

/// Base of every error the engine throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A parameter or input value is invalid (NaN, negative size, empty input, ...).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A value lies outside what a structure can represent (e.g. a voxel key beyond the grid).
class OutOfRange : public Error {
 public:
  using Error::Error;
};

/// A file or byte stream does not have the expected format (foreign, truncated, corrupt).
class FormatError : public Error {
 public:
  using Error::Error;
};

/// A named thing (session, object, file entry) does not exist.
class NotFound : public Error {
 public:
  using Error::Error;
};

/// The operating system refused an I/O operation.
class IoError : public Error {
 public:
  using Error::Error;
};

/// Throws InvalidArgument("<what>: <field> = <value> (<requirement>)") unless `ok`.
void requireArgument(bool ok, const std::string& what, const std::string& field, double value,
                     const std::string& requirement);

}  // namespace pose
