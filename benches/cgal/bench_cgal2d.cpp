// bench_cgal2d.cpp -- performance baseline for CGAL's 2D generalized barycentric
// coordinates (package Barycentric_coordinates_2, CGAL 5.5.1 as shipped by Debian 12).
//
// Reads no input. Generates deterministic inputs:
//   * polygon "convex": regular n-gon, radius 1, vertex i at angle 2*pi*i/n (CCW)
//   * polygon "star"  : same angles, radius 1 for even i and 0.5 for odd i (CCW,
//                       simple, non-convex, star-shaped w.r.t. the origin)
//   for n in {8, 32, 128, 512};
//   * query points: 100000 points, x = -1.2 + (2.4*u[2j]), y = -1.2 + (2.4*u[2j+1])
//     (multiply and add rounded separately, no FMA),
//     u[k] = (splitmix64_k >> 11) * 2^-53, where splitmix64_k is the (k+1)-th
//     output of splitmix64 seeded with SEED (counter based: mix(SEED + (k+1)*G)); this is
//     gbc::shapes::SplitMix64(SEED).points(count, -1.2, 1.2) bit for bit.
//     (Other languages can reproduce it bit for bit.)
//
// Point sets: "all" = the 100000 points; "<polygon>_inside" = the subset of points
// strictly inside the polygon (CGAL::bounded_side_2 == ON_BOUNDED_SIDE).
//
// Methods: mean value (mvc) on both polygons; Wachspress (wp) and discrete
// harmonic (dh) on the convex polygon only. Every method is run with each
// CGAL::Barycentric_coordinates::Computation_policy_2:
//   PRECISE_WITH_EDGE_CASES (the default of the classes and of the *_coordinates_2
//   free functions), PRECISE, FAST_WITH_EDGE_CASES, FAST.
// The class API is used (object built once per case, then
// `coords(query, out_ptr)` per query point, writing n doubles into a preallocated
// std::vector<double> of size points*n). In addition the free function
// CGAL::Barycentric_coordinates::mean_value_coordinates_2(polygon, query, out, policy)
// is timed ("mvcfree"), which constructs the class (and allocates) per query.
//
// PRECISE* policies are O(n^2) per point; for n > 128 they are timed on the first
// QUAD_POINTS_BIG (default 10000) points of the set only (column `points` says how
// many), unless --full is given.
//
// Wachspress / discrete harmonic with *_WITH_EDGE_CASES print a warning to std::cerr
// for every exterior query point; std::cerr is muted (null streambuf) while timing.
//
// Output, one line per case:
//   method polygon n points total_seconds ns_per_point ns_per_point_per_vertex checksum
// method = <mvc|wp|dh|mvcfree>/<policy>, total_seconds = best of the repeats
// (5 repeats; cases shorter than 0.1 s repeat until 0.5 s are spent, at most 100),
// checksum = sum_k out[k] * (k % 7 + 1) over the flat output (k = point*n + i).
// Lines starting with '#' are comments (setup, inside counts, non-finite outputs).
//
// Options: --dump DIR   write the query points and the mvc coordinates (FAST and
//                       PRECISE_WITH_EDGE_CASES) of the first 1000 points as raw
//                       little-endian float64 files
//          --points N   number of query points (default 100000)
//          --repeats R  repeats per case (default 5)
//          --dump-only  with --dump: write the files and skip the timings
//          --full       run PRECISE* policies on all points for every n
//          --only-n N   run only this n (may be repeated)
//          --fast-only  time only the FAST policy (class API), no free function
//          --seed S     the points' seed (default 2019, the crate's benchmarks')

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Barycentric_coordinates_2/Mean_value_coordinates_2.h>
#include <CGAL/Barycentric_coordinates_2/Wachspress_coordinates_2.h>
#include <CGAL/Barycentric_coordinates_2/Discrete_harmonic_coordinates_2.h>
#include <CGAL/version_macros.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <streambuf>
#include <string>
#include <vector>

using K = CGAL::Simple_cartesian<double>;
using Point_2 = K::Point_2;
using Polygon = std::vector<Point_2>;
namespace BC = CGAL::Barycentric_coordinates;
using Policy = BC::Computation_policy_2;

// The crate's benchmarks use seed 2019 (benches/gbc.rs); the original default was 20240601.
static std::uint64_t SEED = 2019ULL;
static const std::uint64_t GOLDEN = 0x9E3779B97F4A7C15ULL;
static const double MIN_TOTAL_SECONDS = 0.5;
static const int MAX_REPEATS = 100;

static std::uint64_t splitmix64_at(std::uint64_t k) {  // (k+1)-th output
  std::uint64_t z = SEED + (k + 1) * GOLDEN;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
static double uniform01(std::uint64_t k) {
  return double(splitmix64_at(k) >> 11) * (1.0 / 9007199254740992.0);  // 2^-53
}

static std::vector<Point_2> make_points(std::size_t count) {
  std::vector<Point_2> q;
  q.reserve(count);
  for (std::size_t j = 0; j < count; ++j) {
    // volatile: keep the multiply and the add separately rounded (no FMA contraction
    // under -march=native), so that other languages reproduce the same bits.
    volatile double tx = 2.4 * uniform01(2 * j);
    volatile double ty = 2.4 * uniform01(2 * j + 1);
    const double x = -1.2 + tx;
    const double y = -1.2 + ty;
    q.emplace_back(x, y);
  }
  return q;
}

static Polygon make_polygon(const std::string& kind, std::size_t n) {
  Polygon p;
  p.reserve(n);
  const double two_pi = 6.283185307179586476925286766559;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = two_pi * double(i) / double(n);
    const double r = (kind == "star" && (i % 2 == 1)) ? 0.5 : 1.0;
    p.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return p;
}

static const char* policy_name(Policy p) {
  switch (p) {
    case Policy::PRECISE_WITH_EDGE_CASES: return "PRECISE_WITH_EDGE_CASES";
    case Policy::PRECISE: return "PRECISE";
    case Policy::FAST_WITH_EDGE_CASES: return "FAST_WITH_EDGE_CASES";
    case Policy::FAST: return "FAST";
  }
  return "?";
}
static bool is_quadratic(Policy p) {
  return p == Policy::PRECISE || p == Policy::PRECISE_WITH_EDGE_CASES;
}

struct NullBuf : std::streambuf {
  int overflow(int c) override { return c; }
};

struct Options {
  std::string dump_dir;
  std::size_t points = 100000;
  int repeats = 5;
  bool full = false;
  bool dump_only = false;
  bool fast_only = false;
  std::size_t quad_points_big = 10000;
  std::vector<std::size_t> only_n;
};

struct Result {
  double best = 0;
  double checksum = 0;
  std::size_t nonfinite = 0;
};

// Runs `body(q_begin, count, out)` `repeats` times, returns the best wall time.
static Result time_case(const std::function<void(const Point_2*, std::size_t, double*)>& body,
                        const std::vector<Point_2>& pts, std::size_t count, std::size_t n,
                        std::vector<double>& out, int repeats) {
  Result r;
  r.best = std::numeric_limits<double>::infinity();
  // At least `repeats` runs; short cases keep going until MIN_TOTAL_SECONDS of
  // measured time have accumulated (at most MAX_REPEATS runs), to damp VM noise.
  double acc = 0;
  for (int rep = 0; rep < repeats || (acc < MIN_TOTAL_SECONDS && rep < MAX_REPEATS); ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    body(pts.data(), count, out.data());
    const auto t1 = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    acc += s;
    if (s < r.best) r.best = s;
  }
  const std::size_t total = count * n;
  double cs = 0;
  std::size_t nf = 0;
  for (std::size_t k = 0; k < total; ++k) {
    const double v = out[k];
    if (!std::isfinite(v)) ++nf;
    cs += v * double(k % 7 + 1);
  }
  r.checksum = cs;
  r.nonfinite = nf;
  return r;
}

static void print_line(const std::string& method, const std::string& polygon, std::size_t n,
                       std::size_t count, const Result& r) {
  const double nspp = r.best * 1e9 / double(count);
  std::printf("%s %s %zu %zu %.6f %.2f %.4f %.10e\n", method.c_str(), polygon.c_str(), n, count,
              r.best, nspp, nspp / double(n), r.checksum);
  if (r.nonfinite)
    std::printf("# nonfinite %s %s %zu: %zu of %zu outputs are NaN/inf\n", method.c_str(),
                polygon.c_str(), n, r.nonfinite, count * n);
  std::fflush(stdout);
}

template <class Coords>
static std::function<void(const Point_2*, std::size_t, double*)> class_body(Coords& c,
                                                                            std::size_t n) {
  return [&c, n](const Point_2* q, std::size_t count, double* out) {
    for (std::size_t j = 0; j < count; ++j) c(q[j], out + j * n);
  };
}

static void write_f64(const std::string& path, const double* data, std::size_t count) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(data), std::streamsize(count * sizeof(double)));
  if (!f) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    std::exit(2);
  }
}

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "missing value for %s\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--dump") opt.dump_dir = next();
    else if (a == "--points") opt.points = std::stoul(next());
    else if (a == "--seed") SEED = std::stoull(next());
    else if (a == "--repeats") opt.repeats = std::stoi(next());
    else if (a == "--full") opt.full = true;
    else if (a == "--dump-only") opt.dump_only = true;
    else if (a == "--fast-only") opt.fast_only = true;
    else if (a == "--only-n") opt.only_n.push_back(std::stoul(next()));
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }

  // The fixed sizes, or the ones asked for (any n >= 3, as the crate's speed_table).
  const std::vector<std::size_t> ns_all = {8, 32, 128, 512};
  std::vector<std::size_t> ns = opt.only_n.empty() ? ns_all : opt.only_n;

  const std::vector<Point_2> all_pts = make_points(opt.points);
  const std::size_t ndump = std::min<std::size_t>(1000, all_pts.size());

  std::printf("# bench_cgal2d: CGAL %s, kernel Simple_cartesian<double>, seed %llu, points %zu, "
              "repeats %d (best of; more, up to %d, until %.1f s measured), "
              "quadratic-policy points for n>128: %s\n",
              CGAL_VERSION_STR, (unsigned long long)SEED, opt.points, opt.repeats, MAX_REPEATS, MIN_TOTAL_SECONDS,
              opt.full ? "all" : std::to_string(opt.quad_points_big).c_str());
  std::printf("# columns: method polygon n points total_seconds ns_per_point "
              "ns_per_point_per_vertex checksum\n");
  std::fflush(stdout);

  if (opt.dump_only && opt.dump_dir.empty()) {
    std::fprintf(stderr, "--dump-only needs --dump DIR\n");
    return 2;
  }
  if (!opt.dump_dir.empty()) {
    std::vector<double> xy(2 * all_pts.size());
    for (std::size_t j = 0; j < all_pts.size(); ++j) {
      xy[2 * j] = all_pts[j].x();
      xy[2 * j + 1] = all_pts[j].y();
    }
    write_f64(opt.dump_dir + "/points.f64", xy.data(), xy.size());
  }

  NullBuf nullbuf;
  std::streambuf* cerr_buf = std::cerr.rdbuf();

  const Policy policies[] = {Policy::PRECISE_WITH_EDGE_CASES, Policy::PRECISE,
                             Policy::FAST_WITH_EDGE_CASES, Policy::FAST};

  for (std::size_t n : ns) {
    for (const std::string kind : {"convex", "star"}) {
      const Polygon poly = make_polygon(kind, n);

      std::vector<Point_2> inside;
      for (const auto& q : all_pts)
        if (CGAL::bounded_side_2(poly.begin(), poly.end(), q, K()) == CGAL::ON_BOUNDED_SIDE)
          inside.push_back(q);
      std::printf("# polygon %s n=%zu: %zu of %zu query points strictly inside\n", kind.c_str(),
                  n, inside.size(), all_pts.size());

      struct Set {
        std::string name;
        const std::vector<Point_2>* pts;
      };
      const Set sets[] = {{kind, &all_pts}, {kind + "_inside", &inside}};

      std::vector<double> out(all_pts.size() * n);

      // Dump for the NumPy agreement check (first 1000 points of the "all" set).
      if (!opt.dump_dir.empty()) {
        for (Policy pol : {Policy::FAST, Policy::PRECISE_WITH_EDGE_CASES}) {
          BC::Mean_value_coordinates_2<Polygon, K> mvc(poly, pol);
          for (std::size_t j = 0; j < ndump; ++j) mvc(all_pts[j], out.data() + j * n);
          write_f64(opt.dump_dir + "/mvc_" + policy_name(pol) + "_" + kind + "_" +
                        std::to_string(n) + ".f64",
                    out.data(), ndump * n);
        }
      }

      if (opt.dump_only) continue;
      for (const Set& set : sets) {
        const std::vector<Point_2>& pts = *set.pts;
        if (pts.empty()) continue;
        for (Policy pol : policies) {
          if (opt.fast_only && pol != Policy::FAST) continue;
          std::size_t count = pts.size();
          if (is_quadratic(pol) && n > 128 && !opt.full)
            count = std::min(count, opt.quad_points_big);

          std::cerr.rdbuf(&nullbuf);
          {
            BC::Mean_value_coordinates_2<Polygon, K> c(poly, pol);
            auto r = time_case(class_body(c, n), pts, count, n, out, opt.repeats);
            std::cerr.rdbuf(cerr_buf);
            print_line(std::string("mvc/") + policy_name(pol), set.name, n, count, r);
          }
          if (kind == "convex") {
            std::cerr.rdbuf(&nullbuf);
            BC::Wachspress_coordinates_2<Polygon, K> c(poly, pol);
            auto r = time_case(class_body(c, n), pts, count, n, out, opt.repeats);
            std::cerr.rdbuf(cerr_buf);
            print_line(std::string("wp/") + policy_name(pol), set.name, n, count, r);

            std::cerr.rdbuf(&nullbuf);
            BC::Discrete_harmonic_coordinates_2<Polygon, K> d(poly, pol);
            r = time_case(class_body(d, n), pts, count, n, out, opt.repeats);
            std::cerr.rdbuf(cerr_buf);
            print_line(std::string("dh/") + policy_name(pol), set.name, n, count, r);
          }
        }
        // Free function (constructs the class, i.e. allocates, per query point).
        if (&set == &sets[0] && !opt.fast_only) {
          for (Policy pol : {Policy::PRECISE_WITH_EDGE_CASES, Policy::FAST}) {
            std::size_t count = pts.size();
            if (is_quadratic(pol) && n > 128 && !opt.full)
              count = std::min(count, opt.quad_points_big);
            auto body = [&poly, n, pol](const Point_2* q, std::size_t cnt, double* o) {
              for (std::size_t j = 0; j < cnt; ++j)
                BC::mean_value_coordinates_2(poly, q[j], o + j * n, pol);
            };
            auto r = time_case(body, pts, count, n, out, opt.repeats);
            print_line(std::string("mvcfree/") + policy_name(pol), set.name, n, count, r);
          }
        }
      }
    }
  }
  return 0;
}
