// test_io.cpp: HDF5 files (round trip, atomic replacement, damaged and truncated files),
// particle and gas snapshots, checkpoint refusals, the checkpoint's array order, durable atomic
// writes and the removal of stale temporary files.
#include <catch2/catch.hpp>
#include <fcntl.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "atomic_file.hpp"
#include "checkpoint.hpp"
#include "hdf5_file.hpp"
#include "scene.hpp"
#include "snapshot.hpp"
#include "summary.hpp"

using namespace spoutflow;
namespace fs = std::filesystem;

namespace {

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "spoutflow-test-io";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::vector<std::string> leftovers(const std::string& path) {
  std::vector<std::string> out;
  const fs::path p(path);
  for (const auto& e : fs::directory_iterator(p.parent_path()))
    if (e.path().filename().string().rfind(p.filename().string() + ".tmp.", 0) == 0) out.push_back(e.path().string());
  return out;
}

void write_sample(const std::string& path, double first) {
  H5Out out(path);
  out.attribute("label", std::string("sample"));
  out.attribute("pi", 3.141592653589793);
  out.attribute("count", std::int64_t(-42));
  out.write("a/b/doubles", std::vector<double>{first, -0.0, 1e-300, 1e300});
  out.write("floats", std::vector<float>{1.5f, -2.25f});
  out.write("i64", std::vector<std::int64_t>{-(std::int64_t(1) << 62), 7});
  out.write("i32", std::vector<std::int32_t>{-5, 5});
  out.write("u32", std::vector<std::uint32_t>{4294967295u});
  out.write("u8", std::vector<std::uint8_t>{0, 255});
  out.write("i8", std::vector<std::int8_t>{-128, 127});
  out.write("empty", std::vector<double>{});
  out.commit();
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("HDF5 round trip of every element type and attribute", "[io]") {
  const std::string path = scratch("roundtrip.h5");
  write_sample(path, 0.1);
  const H5In in(path);
  in.verify();
  CHECK(in.attribute_string("label") == "sample");
  CHECK(in.attribute_double("pi") == 3.141592653589793);
  CHECK(in.attribute_int("count") == -42);
  CHECK(in.read<double>("a/b/doubles") == std::vector<double>{0.1, -0.0, 1e-300, 1e300});
  CHECK(in.read<float>("floats") == std::vector<float>{1.5f, -2.25f});
  CHECK(in.read<std::int64_t>("i64") == std::vector<std::int64_t>{-(std::int64_t(1) << 62), 7});
  CHECK(in.read<std::int32_t>("i32") == std::vector<std::int32_t>{-5, 5});
  CHECK(in.read<std::uint32_t>("u32") == std::vector<std::uint32_t>{4294967295u});
  CHECK(in.read<std::uint8_t>("u8") == std::vector<std::uint8_t>{0, 255});
  CHECK(in.read<std::int8_t>("i8") == std::vector<std::int8_t>{-128, 127});
  CHECK(in.read<double>("empty").empty());
  CHECK(in.has("a/b/doubles"));
  CHECK_FALSE(in.has("a/c/doubles"));
  CHECK(leftovers(path).empty());

  const std::string missing = message_of([&] { in.read<double>("nope"); });
  CHECK(missing.find("has no dataset nope") != std::string::npos);
  const std::string wrong = message_of([&] { in.read<float>("a/b/doubles"); });
  CHECK(wrong.find("holds float64, expected float32") != std::string::npos);
  const std::string sign = message_of([&] { in.read<std::int8_t>("u8"); });
  CHECK(sign.find("holds uint8, expected int8") != std::string::npos);
}

TEST_CASE("An HDF5 write that is not committed leaves the earlier file intact", "[io]") {
  const std::string path = scratch("atomic.h5");
  write_sample(path, 1.0);
  {
    H5Out half(path);
    half.write("a/b/doubles", std::vector<double>{2.0});
    REQUIRE(leftovers(path).size() == 1);
    // destroyed without commit, as when the run fails between opening and finishing
  }
  CHECK(leftovers(path).empty());
  const H5In in(path);
  in.verify();
  CHECK(in.read<double>("a/b/doubles")[0] == 1.0);

  const std::string where = message_of([] { H5Out bad("/nonexistent-spoutflow-dir/x.h5"); });
  CHECK(where.find("/nonexistent-spoutflow-dir/x.h5.tmp.") != std::string::npos);
}

TEST_CASE("Truncated, damaged and foreign files are refused with the file named", "[io]") {
  const std::string path = scratch("damaged.h5");
  write_sample(path, 0.5);
  const auto size = fs::file_size(path);

  SECTION("truncated") {
    fs::resize_file(path, size / 2);
    const std::string m = message_of([&] {
      const H5In in(path);
      in.verify();
    });
    CHECK(m.rfind(path + ": ", 0) == 0);
    CHECK(m.find("truncated") != std::string::npos);
  }
  SECTION("a flipped byte in the data") {
    // the first double is 0.5 = 0x3FE0000000000000; find its bytes and change one
    std::vector<char> bytes(size);
    {
      std::ifstream f(path, std::ios::binary);
      f.read(bytes.data(), std::streamsize(size));
    }
    const double v = 0.5;
    const std::string needle(reinterpret_cast<const char*>(&v), sizeof v);
    const std::size_t at = std::string(bytes.begin(), bytes.end()).find(needle);
    REQUIRE(at != std::string::npos);
    bytes[at + 7] ^= 0x01;
    {
      std::ofstream f(path, std::ios::binary | std::ios::trunc);
      f.write(bytes.data(), std::streamsize(size));
    }
    const H5In in(path);   // the structure is intact
    const std::string m = message_of([&] { in.verify(); });
    CHECK(m.find("content hash mismatch") != std::string::npos);
  }
  SECTION("not HDF5 at all") {
    std::ofstream(path, std::ios::trunc) << "id,x\n1,2\n";
    const std::string m = message_of([&] { const H5In in(path); });
    CHECK(m == path + ": not an HDF5 file (or damaged at its start)");
  }
  SECTION("missing") {
    fs::remove(path);
    const std::string m = message_of([&] { const H5In in(path); });
    CHECK(m.find(path + ": cannot read") == 0);
  }
}

TEST_CASE("Particle and gas snapshots read back as written, with an XDMF index", "[io]") {
  const std::string dir = scratch("snap-out");
  fs::remove_all(dir);
  SnapshotSeries series(dir);
  ParticleFrame f;
  f.step = 120;
  f.time = 0.06;
  for (int i = 0; i < 5; ++i) {
    f.x.push_back(0.01 * i);
    f.y.push_back(-0.02 * i);
    f.z.push_back(0.1 + i);
    f.vx.push_back(i);
    f.vy.push_back(-i);
    f.vz.push_back(2.5 * i);
    f.id.push_back(1000 + i);
    f.zone.push_back(std::int8_t(i % 4));
    f.last_wall.push_back(std::int8_t(i - 1));
  }
  const std::string file = series.add(f);
  f.step = 240;
  f.time = 0.12;
  series.add(f);
  const ParticleFrame r = read_particle_frame(file);
  CHECK(r.step == 120);
  CHECK(r.time == 0.06);
  CHECK(r.x == f.x);
  CHECK(r.y == f.y);
  CHECK(r.z == f.z);
  CHECK(r.vx == f.vx);
  CHECK(r.vy == f.vy);
  CHECK(r.vz == f.vz);
  CHECK(r.id == f.id);
  CHECK(r.zone == f.zone);
  CHECK(r.last_wall == f.last_wall);

  GasFrame g;
  g.nx = 3;
  g.ny = 2;
  g.nz = 4;
  g.dx = 0.005;
  g.origin = {-0.0075, -0.005, 0.0};
  for (int c = 0; c < 24; ++c) {
    g.ux.push_back(c);
    g.uy.push_back(-c);
    g.uz.push_back(0.5 * c);
    g.solid.push_back(std::uint8_t(c % 3 == 0));
  }
  const GasFrame gr = read_gas_frame(series.add(g));
  CHECK(gr.nx == 3);
  CHECK(gr.ny == 2);
  CHECK(gr.nz == 4);
  CHECK(gr.dx == 0.005);
  CHECK(gr.origin == g.origin);
  CHECK(gr.ux == g.ux);
  CHECK(gr.uy == g.uy);
  CHECK(gr.uz == g.uz);
  CHECK(gr.solid == g.solid);

  std::ifstream x(dir + "/particles.xdmf");
  const std::string xml((std::istreambuf_iterator<char>(x)), std::istreambuf_iterator<char>());
  CHECK(xml.find("snapshots/particles_000120.h5:/particles/x") != std::string::npos);
  CHECK(xml.find("snapshots/particles_000240.h5:/particles/vz") != std::string::npos);
  CHECK(xml.find("<Time Value=\"0.12\"/>") != std::string::npos);
  CHECK(fs::exists(dir + "/gas.xdmf"));
  // the XML itself (well-formed, every path a dataset that exists) is checked by an independent
  // reader in tests/check_xdmf.py, on a real run's output
}

TEST_CASE("A checkpoint is refused for another scene, version or format, naming what differs", "[io]") {
  const std::string path = scratch("ckpt.h5");
  Scene s;
  const std::string text = scene_state_text(s);
  REQUIRE(text.find("particles.count = 100000\n") != std::string::npos);
  REQUIRE(text.find("run.duration") == std::string::npos);
  {
    CheckpointWriter w(path, text, "1.2.3");
    std::int64_t step = 77;
    w.io_scalar("step", step);
    w.commit();
  }
  SECTION("same scene and version: the state comes back") {
    CheckpointReader r(path, text, "1.2.3");
    std::int64_t step = 0;
    r.io_scalar("step", step);
    CHECK(step == 77);
    const std::string m = message_of([&] {
      std::int64_t two[2];
      r.io_array("step", two, 2);
    });
    CHECK(m.find("state/step has 1 values, this run has 2") != std::string::npos);
  }
  SECTION("another scene: bad input (SceneError, exit code 2), not a failed read, naming what may change") {
    Scene other = s;
    other.count = 2000;
    std::string m;
    try {
      CheckpointReader r(path, scene_state_text(other), "1.2.3");
    } catch (const SceneError& e) {
      m = e.what();
    }
    CHECK(m.find("from another scene: particles.count = 2000 here, 100000 in the checkpoint") != std::string::npos);
    CHECK(m.find("a restart may change only " + restart_changeable_keys()) != std::string::npos);
  }
  SECTION("only duration, steps, the sort interval and output may change") {
    Scene longer = s;
    longer.duration = 10.0;
    longer.steps = 5;
    longer.sort_interval = 25;   // reorders the particles, changes nothing they do
    longer.statistics.precision = 0.01;   // only sets when the summary warns
    longer.output_dir = "elsewhere";
    CHECK_NOTHROW(CheckpointReader(path, scene_state_text(longer), "1.2.3"));
  }
  SECTION("another version") {
    const std::string m = message_of([&] { CheckpointReader r(path, text, "9.9.9"); });
    CHECK(m.find("written by spoutflow 1.2.3, this is 9.9.9") != std::string::npos);
  }
  SECTION("a snapshot is not a checkpoint") {
    const std::string snap = scratch("not-a-ckpt.h5");
    write_sample(snap, 1.0);
    const std::string m = message_of([&] { CheckpointReader r(snap, text, "1.2.3"); });
    CHECK(m.find("not a spoutflow checkpoint") != std::string::npos);
  }
}

TEST_CASE("An output folder that cannot be written fails before the run, naming it", "[io]") {
  const std::string file = scratch("a-file");
  std::ofstream(file) << "x";
  const std::string m = message_of([&] { prepare_output_dir(file + "/out"); });
  CHECK(m.rfind(file + "/out: cannot create the output folder", 0) == 0);
}

namespace {

// A dataset of a checkpoint as HDF5 itself reads it (the C API, not H5In): its dimensions and
// its values in file order.
template <class T>
std::pair<std::vector<hsize_t>, std::vector<T>> raw_dataset(const std::string& path, const std::string& name, hid_t type) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  REQUIRE(set >= 0);
  const hid_t space = H5Dget_space(set);
  std::vector<hsize_t> dims(std::size_t(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  std::vector<T> values(std::size_t(H5Sget_simple_extent_npoints(space)));
  const herr_t read = H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Sclose(space);
  H5Dclose(set);
  H5Fclose(file);
  REQUIRE(read >= 0);
  return {dims, values};
}

// (i, j) -> a value no other element of the array has.
std::int64_t cell_value(std::size_t i, std::size_t j) { return std::int64_t(100 * i + j + 1); }

}  // namespace

TEST_CASE("A checkpoint stores 2-D Views row-major whatever their layout, and reads them into any layout", "[io]") {
  using Mem = Kokkos::DefaultExecutionSpace::memory_space;
  const std::string path = scratch("layout-ckpt.h5");
  const std::string text = scene_state_text(Scene{});
  Kokkos::View<std::int64_t**, Kokkos::LayoutLeft, Kokkos::HostSpace> left("left", 3, 5);
  Kokkos::View<double**, Kokkos::LayoutRight, Kokkos::HostSpace> right("right", 4, 2);
  Kokkos::View<std::int64_t**, Mem> dev("dev", 6, 7);   // the backend's default layout
  Kokkos::View<float* [3], Kokkos::LayoutRight, Mem> vec("vec", 4);
  const auto dev_h = Kokkos::create_mirror_view(dev);
  const auto vec_h = Kokkos::create_mirror_view(vec);
  for (std::size_t i = 0; i < 7; ++i)
    for (std::size_t j = 0; j < 7; ++j) {
      if (i < 3 && j < 5) left(i, j) = cell_value(i, j);
      if (i < 4 && j < 2) right(i, j) = 0.5 * double(cell_value(i, j));
      if (i < 6) dev_h(i, j) = -cell_value(i, j);
      if (i < 4 && j < 3) vec_h(i, j) = float(cell_value(i, j));
    }
  Kokkos::deep_copy(dev, dev_h);
  Kokkos::deep_copy(vec, vec_h);
  {
    CheckpointWriter w(path, text, "1.2.3");
    w.io("left", left);
    w.io("right", right);
    w.io("dev", dev);
    w.io("vec", vec);
    w.commit();
  }

  // on disk: (rows, cols) datasets, element (i, j) at i * cols + j
  const auto [ldims, lraw] = raw_dataset<std::int64_t>(path, "state/left", H5T_NATIVE_INT64);
  CHECK(ldims == std::vector<hsize_t>{3, 5});
  const auto [ddims, draw] = raw_dataset<std::int64_t>(path, "state/dev", H5T_NATIVE_INT64);
  CHECK(ddims == std::vector<hsize_t>{6, 7});
  const auto [rdims, rraw] = raw_dataset<double>(path, "state/right", H5T_NATIVE_DOUBLE);
  CHECK(rdims == std::vector<hsize_t>{4, 2});
  const auto [vdims, vraw] = raw_dataset<float>(path, "state/vec", H5T_NATIVE_FLOAT);
  CHECK(vdims == std::vector<hsize_t>{4, 3});
  for (std::size_t i = 0; i < 6; ++i)
    for (std::size_t j = 0; j < 7; ++j) {
      INFO("(" << i << ", " << j << ")");
      if (i < 3 && j < 5) CHECK(lraw[i * 5 + j] == cell_value(i, j));
      if (i < 4 && j < 2) CHECK(rraw[i * 2 + j] == 0.5 * double(cell_value(i, j)));
      CHECK(draw[i * 7 + j] == -cell_value(i, j));
      if (i < 4 && j < 3) CHECK(vraw[i * 3 + j] == float(cell_value(i, j)));
    }
  const H5In in(path);
  CHECK(in.attribute_string("array_order") == "row-major");

  // back, each into the other layout (a LayoutLeft device View stands for a CUDA run's default)
  CheckpointReader r(path, text, "1.2.3");
  Kokkos::View<std::int64_t**, Kokkos::LayoutRight, Kokkos::HostSpace> left_back("left_back", 3, 5);
  Kokkos::View<double**, Kokkos::LayoutLeft, Kokkos::HostSpace> right_back("right_back", 4, 2);
  Kokkos::View<std::int64_t**, Kokkos::LayoutLeft, Mem> dev_back("dev_back", 6, 7);
  Kokkos::View<float* [3], Kokkos::LayoutLeft, Mem> vec_back("vec_back", 4);
  r.io("left", left_back);
  r.io("right", right_back);
  r.io("dev", dev_back);
  r.io("vec", vec_back);
  const auto dev_b = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), dev_back);
  const auto vec_b = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), vec_back);
  for (std::size_t i = 0; i < 6; ++i)
    for (std::size_t j = 0; j < 7; ++j) {
      INFO("(" << i << ", " << j << ")");
      if (i < 3 && j < 5) CHECK(left_back(i, j) == cell_value(i, j));
      if (i < 4 && j < 2) CHECK(right_back(i, j) == 0.5 * double(cell_value(i, j)));
      CHECK(dev_b(i, j) == -cell_value(i, j));
      if (i < 4 && j < 3) CHECK(vec_b(i, j) == float(cell_value(i, j)));
    }

  // a transposed shape is refused, not read in the wrong order
  Kokkos::View<std::int64_t**, Kokkos::HostSpace> transposed("transposed", 5, 3);
  const std::string m = message_of([&] { r.io("left", transposed); });
  CHECK(m == path + ": state/left has shape 3 x 5, this run has 5 x 3");
}

TEST_CASE("A checkpoint of format 1 or without its array order is refused, naming the file", "[io]") {
  const std::string path = scratch("old-ckpt.h5");
  const std::string text = scene_state_text(Scene{});
  auto write_old = [&](const std::string& format, bool order) {
    H5Out out(path);
    out.attribute("format", format);
    if (order) out.attribute("array_order", std::string("column-major"));
    out.attribute("version", std::string("1.2.3"));
    out.attribute("scene", text);
    out.write("state/step", std::vector<std::int64_t>{7});
    out.commit();
  };
  write_old("spoutflow-checkpoint-1", false);
  const std::string m1 = message_of([&] { CheckpointReader r(path, text, "1.2.3"); });
  CHECK(m1.rfind(path + ": a checkpoint of format 1 (spoutflow 0.1.0)", 0) == 0);
  CHECK(m1.find("start the run again") != std::string::npos);
  write_old("spoutflow-checkpoint-2", false);
  CHECK(message_of([&] { CheckpointReader r(path, text, "1.2.3"); }) ==
        path + ": array_order is (none), this build reads row-major only");
  write_old("spoutflow-checkpoint-2", true);
  CHECK(message_of([&] { CheckpointReader r(path, text, "1.2.3"); }) ==
        path + ": array_order is column-major, this build reads row-major only");
}

namespace {

std::string contents(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The pid of a child that has exited and been reaped: no process has it (until the pid wraps).
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  REQUIRE(child > 0);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(::kill(child, 0) != 0);
  return child;
}

// What f writes to stderr (file descriptor 2).
std::string stderr_of(const std::function<void()>& f) {
  const std::string log = scratch("stderr.txt");
  std::fflush(stderr);
  const int saved = ::dup(2);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  REQUIRE(fd >= 0);
  ::dup2(fd, 2);
  ::close(fd);
  f();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  return contents(log);
}

}  // namespace

TEST_CASE("Preparing the output folder removes the temporary files of dead runs only", "[io]") {
  const std::string dir = scratch("stale-out");
  fs::remove_all(dir);
  fs::create_directories(dir + "/snapshots");
  const std::string dead = std::to_string(dead_pid());
  const std::vector<std::string> stale = {dir + "/checkpoint.h5.tmp." + dead,
                                          dir + "/snapshots/particles_000100.h5.tmp." + dead,
                                          dir + "/summary.json.tmp." + dead};
  const std::vector<std::string> kept = {
      dir + "/checkpoint.h5.tmp." + std::to_string(::getpid()),    // this process: alive
      dir + "/zones.csv.tmp." + std::to_string(::getppid()),       // its parent: alive
      dir + "/notes.txt.tmp." + dead,                              // not a file spoutflow writes
      dir + "/checkpoint.h5.tmp.x" + dead,                         // not its naming
      dir + "/checkpoint.h5.tmp.",
      dir + "/checkpoint.h5"};
  for (const auto& f : stale) std::ofstream(f) << "partial";
  for (const auto& f : kept) std::ofstream(f) << "keep";
  const std::string report = stderr_of([&] { prepare_output_dir(dir); });
  for (const auto& f : stale) {
    INFO(f);
    CHECK_FALSE(fs::exists(f));
    CHECK(report.find("spoutflow: removed " + f + ", left by a run that was killed while writing\n") != std::string::npos);
  }
  for (const auto& f : kept) {
    INFO(f);
    CHECK(contents(f) == "keep");
    CHECK(report.find(f + ",") == std::string::npos);
  }
}

TEST_CASE("Atomic writes are synced and renamed, and a failed one leaves the earlier file intact", "[io]") {
  const std::string path = scratch("atomic.txt");
  write_file_atomic(path, "one");
  CHECK(contents(path) == "one");
  CHECK(leftovers(path).empty());
  // fsync itself: on a real file and folder it succeeds (a power loss cannot be simulated here)
  CHECK_NOTHROW(sync_path(path));
  CHECK_NOTHROW(sync_path(fs::path(path).parent_path().string()));
  CHECK(message_of([&] { sync_path(path + ".missing"); }).rfind(path + ".missing: cannot open to sync it", 0) == 0);

  SECTION("the temporary file cannot be created") {
    fs::create_directories(temporary_name(path));   // a folder where the temporary file would go
    CHECK(message_of([&] { write_file_atomic(path, "two"); }).rfind(temporary_name(path) + ": cannot open", 0) == 0);
    fs::remove(temporary_name(path));
  }
  SECTION("the temporary file vanished before the rename") {
    CHECK(message_of([&] { replace_durably(path + ".gone", path); }).rfind(path + ".gone: cannot open to sync", 0) == 0);
  }
  SECTION("the rename fails") {
    const std::string tmp = temporary_name(path);
    std::ofstream(tmp) << "two";
    const std::string into_missing = scratch("no-such-folder/atomic.txt");
    CHECK(message_of([&] { replace_durably(tmp, into_missing); }).rfind(into_missing + ": cannot replace", 0) == 0);
    CHECK_FALSE(fs::exists(tmp));
  }
  CHECK(contents(path) == "one");
  write_file_atomic(path, "three");
  CHECK(contents(path) == "three");
  CHECK(leftovers(path).empty());
}
