#pragma once
/// @file
/// The one formatter of dobc's construction-time messages ("dobc: <parameter>: <what is
/// wrong>"): a std::string with `<<` for text, numbers and complex numbers, written with
/// std::snprintf. It takes the place of std::ostringstream there, which links the whole
/// iostream / locale machinery of libstdc++ into a firmware image (docs/embedded.md) and costs
/// template instantiations in every translation unit. Numbers are written as a default-formatted
/// std::ostream writes them (the "C" locale): a floating-point value as `%g` with 6 significant
/// digits (`-0.1`, `1e+10`, `inf`, `-nan`), an integer in decimal, a bool as 1 / 0, a
/// std::complex as `(re,im)`; so a message reads the same as with std::ostringstream.
/// Construction time only: it allocates (std::string). The per-sample path never formats.
#include <complex>
#include <cstdio>
#include <string>
#include <string_view>
#include <type_traits>

namespace dobc {
namespace validate {

/// A message under construction, used like a std::ostringstream: `Message os; os << "must be "
/// << n << "x" << m; fail(param, os.str());`.
class Message {
 public:
  /// Appends text.
  /// @param s the text
  /// @return *this
  Message& operator<<(std::string_view s) {
    text_.append(s.data(), s.size());
    return *this;
  }
  /// Appends text (a NUL-terminated string).
  /// @param s the text
  /// @return *this
  Message& operator<<(const char* s) { return *this << std::string_view(s); }
  /// Appends text.
  /// @param s the text
  /// @return *this
  Message& operator<<(const std::string& s) { return *this << std::string_view(s); }
  /// Appends one character.
  /// @param c the character
  /// @return *this
  Message& operator<<(char c) {
    text_.push_back(c);
    return *this;
  }
  /// Appends a number: a bool as 1 / 0, an integer in decimal, a floating-point value with
  /// `%g` (6 significant digits, as std::ostream's default; a long double is rounded to double
  /// first). (signed / unsigned char, which std::ostream writes as characters, are not taken.)
  /// @param v the number
  /// @return *this
  template <class T,
            std::enable_if_t<std::is_arithmetic_v<T> && !std::is_same_v<T, char> &&
                                 !std::is_same_v<T, signed char> &&
                                 !std::is_same_v<T, unsigned char>,
                             int> = 0>
  Message& operator<<(T v) {
    char buf[64];
    int n = 0;
    if constexpr (std::is_same_v<T, bool>) {
      n = std::snprintf(buf, sizeof buf, "%d", v ? 1 : 0);
    } else if constexpr (std::is_floating_point_v<T>) {
      n = std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
    } else if constexpr (std::is_signed_v<T>) {
      n = std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
    } else {
      n = std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(v));
    }
    if (n > 0) text_.append(buf, n < static_cast<int>(sizeof buf) ? static_cast<std::size_t>(n) : sizeof buf - 1);
    return *this;
  }
  /// Appends a complex number as std::ostream does: `(re,im)`.
  /// @param z the number
  /// @return *this
  template <class T>
  Message& operator<<(const std::complex<T>& z) {
    return *this << '(' << z.real() << ',' << z.imag() << ')';
  }
  /// The text so far.
  /// @return the message
  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

}  // namespace validate
}  // namespace dobc
