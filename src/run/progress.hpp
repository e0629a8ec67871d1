// progress.hpp: the progress line of long runs: simulated time, percent, throughput and ETA,
// redrawn in place with a bar on a terminal, as plain periodic lines otherwise (logs, CI); and
// the lines of a lattice spin-up and of its averaging toward a tolerance.
#pragma once
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

#include "field_average.hpp"
#include "spout_bed.hpp"

namespace spoutflow {

class Progress {
 public:
  // t_start: simulated time the run starts from (a restart), so rate and ETA are of this part
  Progress(bool quiet, double every_s, double t_end, std::int64_t particles, double t_start = 0.0)
      : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0), every_(tty_ ? 0.25 : every_s), t_end_(t_end),
        t_start_(t_start), particles_(particles) {}

  // elapsed: wall-clock seconds; t: simulated seconds; steps: steps done since t_start
  void update(double elapsed, double t, std::int64_t steps, bool last = false) {
    if (quiet_ || (!last && elapsed - last_ < every_)) return;
    last_ = elapsed;
    const double frac = t_end_ > 0 ? t / t_end_ : 1.0;
    const double rate = elapsed > 0 ? double(steps) * double(particles_) / elapsed : 0.0;
    const double part = t_end_ > t_start_ ? (t - t_start_) / (t_end_ - t_start_) : 1.0;
    const double eta = part > 0 ? elapsed * (1.0 - part) / part : 0.0;
    std::fprintf(stderr, "%s[spoutflow] %st = %.4f / %.4f s  %5.1f %%  %.3g particle-steps/s  ETA %s%s",
                 tty_ ? "\r" : "", tty_ ? bar(frac).c_str() : "", t, t_end_, 100.0 * frac, rate, clock(eta).c_str(),
                 tty_ && !last ? "   " : "\n");
    std::fflush(stderr);
  }

 private:
  // "[########            ] " on a terminal only (logs keep the plain line).
  static std::string bar(double frac) {
    constexpr int width = 20;
    const int filled = frac <= 0 ? 0 : frac >= 1 ? width : int(frac * width);
    return "[" + std::string(std::size_t(filled), '#') + std::string(std::size_t(width - filled), ' ') + "] ";
  }
  static std::string clock(double s) {
    char buf[32];
    const long v = long(s + 0.5);
    if (v >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", v / 3600, (v / 60) % 60);
    else std::snprintf(buf, sizeof buf, "%ldm%02lds", v / 60, v % 60);
    return buf;
  }
  bool quiet_, tty_;
  double every_, t_end_, t_start_;
  std::int64_t particles_;
  double last_ = -1e30;
};

// While the lattice spins up (minutes on a fine lattice): a line every `every_s` of wall time
// (none when quiet).
class SpinupProgress {
 public:
  SpinupProgress(bool quiet, double spinup_time, double steady_tolerance, double every_s = 5.0)
      : quiet_(quiet), total_(spinup_time), tol_(steady_tolerance), every_(every_s),
        start_(std::chrono::steady_clock::now()) {}

  // gas_time: s of gas spun up so far; residual: the last check's max|u - u_prev| / max|u|
  void update(double gas_time, double residual) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (quiet_ || wall - last_ < every_) return;
    last_ = wall;
    std::fprintf(stderr, "[spoutflow] gas: spin-up, %.3g of %.3g s of gas, residual %.3g (steady_tolerance %.3g), %.0f s\n",
                 gas_time, total_, residual, tol_, wall);
    std::fflush(stderr);
  }

 private:
  bool quiet_;
  double total_, tol_, every_;
  std::chrono::steady_clock::time_point start_;
  double last_ = 0.0;
};

// While a frozen field averages toward lattice.average_tolerance: a line at each window given
// up and every `every_s` of wall time otherwise (none when quiet or without a tolerance).
class AverageProgress {
 public:
  AverageProgress(bool quiet, double tolerance, double every_s = 5.0)
      : quiet_(quiet || tolerance <= 0.0), every_(every_s), start_(std::chrono::steady_clock::now()) {}

  // gas_time: s of gas time since the spin-up; restart: the window is being given up
  void update(const GasAverage& a, double gas_time, bool restart) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (quiet_ || (!restart && wall - last_ < every_)) return;
    last_ = wall;
    const int w = a.widest(), d = a.drifting();
    std::fprintf(stderr,
                 "[spoutflow] gas: averaging, %.3g s after the spin-up: window %.3g s, widest +- %.3g m/s (%s), "
                 "drift %.3g m/s (%s), tolerance %.3g%s\n",
                 gas_time, a.time, a.half_width[w], zone_name(w), a.drift[d], zone_name(d), a.tolerance,
                 restart ? ": still drifting, starting the window again" : "");
    std::fflush(stderr);
  }

 private:
  bool quiet_;
  double every_;
  std::chrono::steady_clock::time_point start_;
  double last_ = 0.0;
};

}  // namespace spoutflow
