#pragma once
// The two error channels of tagforge.
//  * InputError: the user's input is wrong (spec, mesh file, flag). Carries the file and the
//    JSON pointer so the CLI can print `error: FILE: /json/pointer: what is wrong` and exit 2.
//  * InternalError (raised by the TF_CHECK macros): an invariant of ours broke. Prints both
//    values of the comparison; the CLI maps it to exit code 3.
#include <sstream>
#include <stdexcept>
#include <string>

namespace tagforge {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string pointer, std::string message);
  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& message() const { return message_; }
  // Returns a copy with the file filled in when it was not known where the error was raised.
  InputError withFile(const std::string& file) const;

 private:
  std::string file_, pointer_, message_;
};

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void checkFailed(const char* file, int line, const std::string& what);
template <class A, class B>
[[noreturn]] void checkOpFailed(const char* file, int line, const char* expr, const A& a,
                                const B& b) {
  std::ostringstream os;
  os.precision(17);
  os << "check failed: " << expr << " (" << a << " vs " << b << ")";
  checkFailed(file, line, os.str());
}
}  // namespace detail
}  // namespace tagforge

#define TF_CHECK(cond)                                                              \
  do {                                                                              \
    if (!(cond)) ::tagforge::detail::checkFailed(__FILE__, __LINE__, "check failed: " #cond); \
  } while (0)
#define TF_CHECK_OP_(a, b, op)                                                      \
  do {                                                                              \
    const auto& tf_a_ = (a);                                                        \
    const auto& tf_b_ = (b);                                                        \
    if (!(tf_a_ op tf_b_))                                                          \
      ::tagforge::detail::checkOpFailed(__FILE__, __LINE__, #a " " #op " " #b, tf_a_, tf_b_); \
  } while (0)
#define TF_CHECK_EQ(a, b) TF_CHECK_OP_(a, b, ==)
#define TF_CHECK_NE(a, b) TF_CHECK_OP_(a, b, !=)
#define TF_CHECK_LT(a, b) TF_CHECK_OP_(a, b, <)
#define TF_CHECK_LE(a, b) TF_CHECK_OP_(a, b, <=)
#define TF_CHECK_GT(a, b) TF_CHECK_OP_(a, b, >)
#define TF_CHECK_GE(a, b) TF_CHECK_OP_(a, b, >=)
