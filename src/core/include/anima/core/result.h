#pragma once
// Error and Result<T>: how anything that reads outside input reports failure.
// An Error names the file, where in it (byte offset, JSON path, node name) and what is wrong;
// tools print it as "anima: FILE: WHERE: WHAT" and exit non-zero.

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace anima {

struct Error {
  std::string file;   // path of the input, empty when not about a file
  std::string where;  // location inside it ("byte 120", "nodes[3].children", "joint 'hips'")
  std::string what;   // what is wrong, a sentence without a trailing period

  // "FILE: WHERE: WHAT", leaving out empty parts.
  std::string message() const;

  // Returns a copy with the file set where it was unknown (for errors raised deep inside parsers).
  Error in_file(std::string path) const;
};

Error make_error(std::string what, std::string where = {}, std::string file = {});

// Value or Error. Deliberately small: has_value / value / error, and ANIMA_TRY for propagation.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}         // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}     // NOLINT: implicit by design

  bool has_value() const { return v_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & { assert(has_value()); return std::get<0>(v_); }
  const T& value() const& { assert(has_value()); return std::get<0>(v_); }
  T&& value() && { assert(has_value()); return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { assert(!has_value()); return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Result<void>: success or an Error.
struct Ok {};
using Status = Result<Ok>;
inline Status ok() { return Ok{}; }

}  // namespace anima

// Evaluates a Result expression; on error returns that error from the enclosing function.
#define ANIMA_CONCAT_INNER(a, b) a##b
#define ANIMA_CONCAT(a, b) ANIMA_CONCAT_INNER(a, b)
#define ANIMA_TRY_IMPL(tmp, decl, expr)      \
  auto tmp = (expr);                         \
  if (!tmp.has_value()) return tmp.error();  \
  decl = std::move(tmp).value()
#define ANIMA_TRY(decl, expr) ANIMA_TRY_IMPL(ANIMA_CONCAT(anima_try_, __LINE__), decl, expr)
#define ANIMA_CHECK(expr)                                        \
  do {                                                           \
    auto anima_check_ = (expr);                                  \
    if (!anima_check_.has_value()) return anima_check_.error();  \
  } while (0)
