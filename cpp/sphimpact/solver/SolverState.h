#pragma once
// The complete state of a run as named arrays: what a checkpoint holds, so that a run read back
// continues bit for bit as if never stopped. Reals and integers by name, and the byte images of the
// parameter structs (options, materials), valid for the build that wrote them only: `layout`
// records their sizes and the format, and a reader refuses another.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sphimpact {

struct SolverState {
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;
  std::map<std::string, std::vector<std::uint8_t>> bytes;

  void put(const std::string& key, const std::vector<double>& v) { reals[key] = v; }
  void put(const std::string& key, double v) { reals[key] = {v}; }
  template <class T, class = std::enable_if_t<std::is_integral_v<T>>>
  void put_int(const std::string& key, const std::vector<T>& v) {
    integers[key].assign(v.begin(), v.end());
  }
  void put_count(const std::string& key, std::int64_t v) { integers[key] = {v}; }
  template <class T>
  void put_image(const std::string& key, const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "only plain structs have a byte image");
    std::vector<std::uint8_t>& b = bytes[key];
    b.resize(sizeof(T));
    std::memcpy(b.data(), &value, sizeof(T));
  }

  bool has(const std::string& key) const { return reals.count(key) || integers.count(key) || bytes.count(key); }
  const std::vector<double>& real(const std::string& key) const { return find(reals, key); }
  double scalar(const std::string& key) const { return one(real(key), key); }
  const std::vector<std::int64_t>& integer(const std::string& key) const { return find(integers, key); }
  std::int64_t count(const std::string& key) const { return one(integer(key), key); }
  /// The array of `key`, which must hold exactly n values.
  const std::vector<double>& real(const std::string& key, std::size_t n) const { return sized(real(key), key, n); }
  const std::vector<std::int64_t>& integer(const std::string& key, std::size_t n) const {
    return sized(integer(key), key, n);
  }
  template <class T>
  T image(const std::string& key) const {
    static_assert(std::is_trivially_copyable_v<T>, "only plain structs have a byte image");
    const std::vector<std::uint8_t>& b = find(bytes, key);
    if (b.size() != sizeof(T)) bad(key, "holds " + std::to_string(b.size()) + " bytes, this build needs " + std::to_string(sizeof(T)));
    T value;
    std::memcpy(&value, b.data(), sizeof(T));
    return value;
  }

 private:
  [[noreturn]] static void bad(const std::string& key, const std::string& what) {
    throw std::invalid_argument("checkpoint: '" + key + "' " + what);
  }
  template <class M>
  static const typename M::mapped_type& find(const M& m, const std::string& key) {
    const auto it = m.find(key);
    if (it == m.end()) bad(key, "is missing");
    return it->second;
  }
  template <class V>
  static const V& sized(const V& v, const std::string& key, std::size_t n) {
    if (v.size() != n) bad(key, "holds " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
    return v;
  }
  template <class V>
  static typename V::value_type one(const V& v, const std::string& key) {
    return sized(v, key, 1).front();
  }
};

namespace detail {
// Read a saved array into a part's own: the same buffer when the size agrees (a pinned view of it
// stays valid).
template <class T>
void restore(std::vector<T>& into, const std::vector<T>& from) {
  if (into.size() == from.size()) std::copy(from.begin(), from.end(), into.begin());
  else into = from;
}
}  // namespace detail

}  // namespace sphimpact
