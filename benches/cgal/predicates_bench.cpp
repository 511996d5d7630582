// CGAL side of benches/compare_predicates.sh: times Epick's filtered exact predicates on the
// input files written by the Rust side (benches/predicates_compare.rs) and writes CGAL's raw
// signs, so that the Rust side can count sign disagreements and print one table.
//
// usage: predicates_bench <predicate> <input.bin> <reps> <signs.out>
//   predicate: orient2d | orient3d | incircle | insphere | power_incircle | power_insphere
//   input.bin: little-endian f64, one tuple of points after another, each point [x, y(, z)(, w)]
//   signs.out: one int8 per tuple, CGAL's own sign (no convention mapping here)
// After one untimed pass (which writes the signs):
//   reps > 0: times reps full passes, prints one line "<median ns per call> <min ns per call>";
//   reps = 0: prints "ready", then times one full pass per line read on stdin and prints its
//             ns per call, until end of input. The Rust side uses this to alternate CGAL's passes
//             with its own, so that a change of machine load hits all implementations alike.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_2 P2;
typedef K::Point_3 P3;
typedef K::Weighted_point_2 WP2;
typedef K::Weighted_point_3 WP3;

static std::vector<double> read_doubles(const char* path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::cerr << "cannot open " << path << "\n";
    std::exit(2);
  }
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() % sizeof(double) != 0) {
    std::cerr << path << ": size is not a multiple of 8\n";
    std::exit(2);
  }
  std::vector<double> v(bytes.size() / sizeof(double));
  std::memcpy(v.data(), bytes.data(), bytes.size());  // x86-64 is little-endian, like the file
  return v;
}

// Points are converted to CGAL types before timing, as the Rust side converts to arrays before
// timing: both clocks then see only the predicate calls and the stores of their results.
template <class Pt, int P>
struct Tuples {
  std::vector<Pt> pts;
  size_t n = 0;
  const Pt& at(size_t i, int j) const { return pts[i * P + j]; }
};

template <int P>
static Tuples<P2, P> make_p2(const std::vector<double>& v) {
  Tuples<P2, P> t;
  t.n = v.size() / (2 * P);
  for (size_t i = 0; i < t.n * P; ++i) t.pts.emplace_back(v[2 * i], v[2 * i + 1]);
  return t;
}
template <int P>
static Tuples<P3, P> make_p3(const std::vector<double>& v) {
  Tuples<P3, P> t;
  t.n = v.size() / (3 * P);
  for (size_t i = 0; i < t.n * P; ++i) t.pts.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return t;
}
template <int P>
static Tuples<WP2, P> make_wp2(const std::vector<double>& v) {
  Tuples<WP2, P> t;
  t.n = v.size() / (3 * P);
  for (size_t i = 0; i < t.n * P; ++i) t.pts.emplace_back(P2(v[3 * i], v[3 * i + 1]), v[3 * i + 2]);
  return t;
}
template <int P>
static Tuples<WP3, P> make_wp3(const std::vector<double>& v) {
  Tuples<WP3, P> t;
  t.n = v.size() / (4 * P);
  for (size_t i = 0; i < t.n * P; ++i)
    t.pts.emplace_back(P3(v[4 * i], v[4 * i + 1], v[4 * i + 2]), v[4 * i + 3]);
  return t;
}

// One untimed pass (warm caches, and it produces the signs), then `reps` timed full passes.
template <class T, class F>
static void run(const T& t, F f, int reps, const char* signs_path) {
  std::vector<int8_t> out(t.n);
  auto pass = [&] {
    for (size_t i = 0; i < t.n; ++i) out[i] = static_cast<int8_t>(f(t, i));
    // Keeps the stores observable without adding work inside the loop.
    asm volatile("" : : "r"(out.data()) : "memory");
  };
  pass();
  {
    std::ofstream s(signs_path, std::ios::binary);
    s.write(reinterpret_cast<const char*>(out.data()), out.size());
  }
  if (reps == 0) {
    std::printf("ready\n");
    std::fflush(stdout);
    std::string line;
    while (std::getline(std::cin, line)) {
      auto t0 = std::chrono::steady_clock::now();
      pass();
      auto t1 = std::chrono::steady_clock::now();
      std::printf("%.3f\n", std::chrono::duration<double, std::nano>(t1 - t0).count() / double(t.n));
      std::fflush(stdout);
    }
    return;
  }
  std::vector<double> ns;
  for (int r = 0; r < reps; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    pass();
    auto t1 = std::chrono::steady_clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(t.n));
  }
  std::sort(ns.begin(), ns.end());
  std::printf("%.3f %.3f\n", ns[ns.size() / 2], ns.front());
}

int main(int argc, char** argv) {
  if (argc != 5) {
    std::cerr << "usage: " << argv[0] << " <predicate> <input.bin> <reps> <signs.out>\n";
    return 2;
  }
  const std::string pred = argv[1];
  const std::vector<double> v = read_doubles(argv[2]);
  const int reps = std::max(0, std::atoi(argv[3]));
  const char* signs = argv[4];
  K k;

  if (pred == "orient2d") {
    auto o = k.orientation_2_object();
    run(make_p2<3>(v), [&](const Tuples<P2, 3>& t, size_t i) {
      return int(o(t.at(i, 0), t.at(i, 1), t.at(i, 2)));
    }, reps, signs);
  } else if (pred == "orient3d") {
    auto o = k.orientation_3_object();
    run(make_p3<4>(v), [&](const Tuples<P3, 4>& t, size_t i) {
      return int(o(t.at(i, 0), t.at(i, 1), t.at(i, 2), t.at(i, 3)));
    }, reps, signs);
  } else if (pred == "incircle") {
    auto s = k.side_of_oriented_circle_2_object();
    run(make_p2<4>(v), [&](const Tuples<P2, 4>& t, size_t i) {
      return int(s(t.at(i, 0), t.at(i, 1), t.at(i, 2), t.at(i, 3)));
    }, reps, signs);
  } else if (pred == "insphere") {
    auto s = k.side_of_oriented_sphere_3_object();
    run(make_p3<5>(v), [&](const Tuples<P3, 5>& t, size_t i) {
      return int(s(t.at(i, 0), t.at(i, 1), t.at(i, 2), t.at(i, 3), t.at(i, 4)));
    }, reps, signs);
  } else if (pred == "power_incircle") {
    auto s = k.power_side_of_oriented_power_circle_2_object();
    run(make_wp2<4>(v), [&](const Tuples<WP2, 4>& t, size_t i) {
      return int(s(t.at(i, 0), t.at(i, 1), t.at(i, 2), t.at(i, 3)));
    }, reps, signs);
  } else if (pred == "power_insphere") {
    auto s = k.power_side_of_oriented_power_sphere_3_object();
    run(make_wp3<5>(v), [&](const Tuples<WP3, 5>& t, size_t i) {
      return int(s(t.at(i, 0), t.at(i, 1), t.at(i, 2), t.at(i, 3), t.at(i, 4)));
    }, reps, signs);
  } else {
    std::cerr << "unknown predicate " << pred << "\n";
    return 2;
  }
  return 0;
}
