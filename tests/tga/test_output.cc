// The output policy's temporaries (issue 15): a held temporary is a live
// writer's, an unheld one a killed run's; a child writer dies with ginga.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <fstream>
#include <thread>

#include "test_util.h"
#include "tga/error.h"
#include "tga/output.h"

namespace fs = std::filesystem;

namespace {

// Dead: gone, or a zombie waiting for a parent that is not ours.
bool process_dead(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_field, name, state;
  if (!(stat >> pid_field >> name >> state)) return true;
  return state == "Z" || state == "X";
}

// Polls until `pid` is dead, at most about 10 s (a loaded machine).
bool dies(pid_t pid) {
  for (int i = 0; i < 1000; ++i) {
    if (process_dead(pid)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

TEST_CASE("Temporaries: a live writer's is kept, a killed run's removed and named, commit renames", "[output]") {
  const auto dir = test_util::temp_dir("output-temps");
  const std::string out = (dir / "take.mp4").string();
  {
    tga::TemporaryOutput live(out, ".mp4");
    CHECK(live.name().rfind(out + ".ginga-tmp.", 0) == 0);
    CHECK(live.name().size() == out.size() + std::string(".ginga-tmp.").size() + 6 + 4);
    std::ofstream(out + ".ginga-tmp.Ab12Cd") << "left by a kill";
    std::ofstream(out + ".ginga-tmp.Ab12Cd.mp4") << "left by a killed ffmpeg";
    std::ofstream(out + ".ginga-tmp.short") << "not a temporary of ours";
    std::ofstream(out + ".tmp.backup") << "the user's own";
    std::ofstream(out + ".tmp.backup.txt") << "the user's own";
    std::ofstream((dir / "other.mp4.ginga-tmp.Ab12Cd").string()) << "another output's";
    const std::vector<std::string> removed = tga::remove_stale_temporaries(out);
    CHECK(removed.size() == 2);
    CHECK(fs::exists(live.name()));
    CHECK(!fs::exists(out + ".ginga-tmp.Ab12Cd"));
    CHECK(!fs::exists(out + ".ginga-tmp.Ab12Cd.mp4"));
    CHECK(fs::exists(out + ".ginga-tmp.short"));
    CHECK(fs::exists(out + ".tmp.backup"));
    CHECK(fs::exists(out + ".tmp.backup.txt"));
    CHECK(fs::exists(dir / "other.mp4.ginga-tmp.Ab12Cd"));
    std::ofstream(live.name()) << "frames";
    live.commit();
  }
  std::ifstream in(out);
  std::string text;
  in >> text;
  CHECK(text == "frames");
  {
    tga::TemporaryOutput dropped((dir / "never.mp4").string(), ".mp4");
    CHECK(fs::exists(dropped.name()));
  }
  CHECK(!fs::exists(dir / "never.mp4"));
  size_t temps = 0;
  for (const auto& e : fs::directory_iterator(dir))
    temps += e.path().filename().string().find("never.mp4.ginga-tmp.") == 0;
  CHECK(temps == 0);
  fs::remove_all(dir);
}

TEST_CASE("A child writer gets the data, and dies with its parent", "[output]") {
  const auto dir = test_util::temp_dir("output-child");
  const std::string copy = (dir / "copy.txt").string();
  {
    tga::ChildInputPipe cat("cat > '" + copy + "'");
    REQUIRE(cat.stream());
    std::fputs("through the pipe\n", cat.stream());
    CHECK(cat.close() == 0);
  }
  std::ifstream in(copy);
  std::string line;
  std::getline(in, line);
  CHECK(line == "through the pipe");
  {
    tga::ChildInputPipe fails("sh -c 'exit 3'");
    CHECK(WEXITSTATUS(fails.close()) == 3);
  }
  // A parent killed while its child still reads: the child is killed too
  // (without the death signal `sleep` would outlive it by 60 s).
  int report[2];
  REQUIRE(::pipe(report) == 0);
  const pid_t parent = ::fork();
  REQUIRE(parent >= 0);
  if (parent == 0) {
    tga::ChildInputPipe child("sleep 60");
    const pid_t pid = child.pid();
    if (::write(report[1], &pid, sizeof pid) != sizeof pid) ::_exit(1);
    ::pause();  // until killed
    ::_exit(0);
  }
  pid_t child = -1;
  REQUIRE(::read(report[0], &child, sizeof child) == sizeof child);
  CHECK(!process_dead(child));
  ::kill(parent, SIGKILL);
  ::waitpid(parent, nullptr, 0);
  CHECK(dies(child));
  ::close(report[0]), ::close(report[1]);
  fs::remove_all(dir);
}

TEST_CASE("SIGTERM removes the temporaries in flight, then kills as it would", "[output]") {
  const auto dir = test_util::temp_dir("output-signal");
  const std::string out = (dir / "take.mp4").string();
  int report[2];
  REQUIRE(::pipe(report) == 0);
  const pid_t writer = ::fork();
  REQUIRE(writer >= 0);
  if (writer == 0) {
    tga::remove_temporaries_on_signal();
    tga::TemporaryOutput tmp(out, ".mp4");
    const char ready = 1;
    if (::write(report[1], &ready, 1) != 1) ::_exit(1);
    ::pause();  // until the signal
    ::_exit(0);
  }
  char ready = 0;
  REQUIRE(::read(report[0], &ready, 1) == 1);
  size_t before = 0;
  for (const auto& e : fs::directory_iterator(dir))
    before += e.path().filename().string().find("take.mp4.ginga-tmp.") == 0;
  CHECK(before == 1);
  ::kill(writer, SIGTERM);
  int status = 0;
  ::waitpid(writer, &status, 0);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM);
  CHECK(fs::is_empty(dir));
  ::close(report[0]), ::close(report[1]);
  fs::remove_all(dir);
}
