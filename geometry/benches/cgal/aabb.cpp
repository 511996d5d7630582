// CGAL's AABB tree (Epick) closest-point queries on the files written by
// `cargo run --release -p monge-geometry --example bvh_throughput -- --dump DIR`, for
// geometry/benches/compare_aabb.sh. Prints one JSON line: build and query seconds, queries per second, and the
// sum of squared distances (to check that both programs answered the same queries the same way).
//
//   aabb SURFACE.off QUERIES.txt
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_3 Point;
typedef K::Triangle_3 Triangle;
typedef std::vector<Triangle>::iterator Iterator;
typedef CGAL::AABB_triangle_primitive<K, Iterator> Primitive;
typedef CGAL::AABB_traits<K, Primitive> Traits;
typedef CGAL::AABB_tree<Traits> Tree;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: aabb SURFACE.off QUERIES.txt\n";
    return 2;
  }
  std::ifstream off(argv[1]);
  std::string header;
  std::size_t nv, nf, ne;
  if (!(off >> header >> nv >> nf >> ne) || header != "OFF") {
    std::cerr << "aabb: bad OFF header\n";
    return 1;
  }
  std::vector<Point> v(nv);
  for (auto& p : v) {
    double x, y, z;
    off >> x >> y >> z;
    p = Point(x, y, z);
  }
  std::vector<Triangle> tris;
  tris.reserve(nf);
  for (std::size_t i = 0; i < nf; ++i) {
    std::size_t k, a, b, c;
    off >> k >> a >> b >> c;
    if (!off || k != 3 || a >= nv || b >= nv || c >= nv) {
      std::cerr << "aabb: bad face " << i << "\n";
      return 1;
    }
    tris.emplace_back(v[a], v[b], v[c]);
  }
  std::ifstream qf(argv[2]);
  std::vector<Point> qs;
  double x, y, z;
  while (qf >> x >> y >> z) qs.emplace_back(x, y, z);

  auto t0 = std::chrono::steady_clock::now();
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  auto t1 = std::chrono::steady_clock::now();
  double sum = 0.0;
  for (const auto& q : qs) sum += tree.squared_distance(q);
  auto t2 = std::chrono::steady_clock::now();
  double build = std::chrono::duration<double>(t1 - t0).count();
  double query = std::chrono::duration<double>(t2 - t1).count();
  std::printf("{\"triangles\":%zu,\"queries\":%zu,\"build_s\":%.6f,\"query_s\":%.6f,\"queries_per_s\":%.6e,"
              "\"sum_dist2\":%.17g}\n",
              tris.size(), qs.size(), build, query, qs.size() / query, sum);
  return 0;
}
