#include <catch2/catch.hpp>

#include "test_util.h"
#include "tga/error.h"
#include "tga/meter.h"

using namespace tga;

namespace {
std::string beat_error(const std::string& text, std::optional<double> downbeat = std::nullopt) {
  return test_util::error_of([&] { parse_beat_file(text, "beats.txt", downbeat); });
}

std::string validate_error(const BeatList& b, int bar, double t0, double t1) {
  return test_util::error_of([&] { validate_beats(b, bar, t0, t1); });
}
}  // namespace

TEST_CASE("Beat files in every annotation layout", "[meter]") {
  const std::vector<double> want = {0.5, 1.0, 1.5, 2.0};
  for (const std::string& text :
       {std::string("0.5\n1.0\n1.5\n2.0\n"), std::string("time,label\n0.5,a\n1.0,b\n1.5,c\n2.0,d\n"),
        std::string("0.5\tx\r\n1.0\ty\r\n1.5\tz\r\n2.0\tw\r\n"), std::string("# beats\n0.5 one\n\n1.0 two\n1.5\n2.0\n"),
        std::string("TIME\n0.5\n1\n1.5\n2")}) {
    const BeatList b = parse_beat_file(text, "b.txt", std::nullopt);
    CHECK(b.times == want);
    CHECK(b.downbeat == 0);
  }
}

TEST_CASE("The downbeat comes from labels or --downbeat", "[meter]") {
  // Sonic Visualiser bar.beat labels: the first "x.1" is a downbeat.
  CHECK(parse_beat_file("0.1\t0.3\n0.6\t0.4\n1.1\t1.1\n1.6\t1.2\n", "b", std::nullopt).downbeat == 2);
  // Beat-in-bar numbers.
  CHECK(parse_beat_file("0.1,3\n0.6,4\n1.1,1\n1.6,2\n", "b", std::nullopt).downbeat == 2);
  // --downbeat picks the nearest beat and overrides labels.
  CHECK(parse_beat_file("0.1\t1.1\n0.6\t1.2\n1.1\t2.1\n", "b", 0.62).downbeat == 1);
  CHECK_THAT(beat_error("0.1\n0.6\n1.1\n", 0.35), Catch::Contains("no beat within a quarter beat of --downbeat 0.350"));
}

TEST_CASE("Bad beat annotations are clear errors", "[meter]") {
  CHECK_THAT(beat_error("0.5\n1.0\n0.9\n"), Catch::Contains("beats.txt:3:") && Catch::Contains("must increase"));
  CHECK_THAT(beat_error("0.5\n0.5\n"), Catch::Contains("beats.txt:2:") && Catch::Contains("must increase"));
  CHECK_THAT(beat_error("0.5\nnan\n"), Catch::Contains("beats.txt:2:") && Catch::Contains("not a finite"));
  CHECK_THAT(beat_error("0.5\n1.0\nabc\n"), Catch::Contains("beats.txt:3:") && Catch::Contains("expected a beat time"));
  CHECK_THAT(beat_error("# nothing\n"), Catch::Contains("no beat times"));
  const BeatList b = parse_beat_file("0.5\n1.0\n1.5\n2.0\n", "beats.txt", std::nullopt);
  CHECK_THAT(validate_error(b, 4, 0, 10), Catch::Contains("fewer beats than one bar") && Catch::Contains("needs 5"));
  CHECK(validate_error(b, 3, 0, 10) == "no error");
  CHECK_THAT(validate_error(b, 2, 0.0, 1.8),
             Catch::Contains("beats.txt:4:") && Catch::Contains("outside the recording"));
  CHECK_THAT(validate_error(b, 2, 0.7, 5.0),
             Catch::Contains("beats.txt:1:") && Catch::Contains("outside the recording"));
}

TEST_CASE("Metric grid on hand-built beats with tempo drift", "[meter]") {
  BeatList b;
  b.times = {0.0, 1.0, 2.5, 3.0, 4.0, 4.2};  // intervals 1, 1.5, 0.5, 1, 0.2
  const MetricGrid g = make_metric_grid(b, 2, 2);
  REQUIRE(g.cycles == 2);  // beats 0-2.5 and 2.5-4.0; 4.0-4.2 is an incomplete cycle
  CHECK(g.classes() == 4);
  CHECK(g.times == std::vector<double>{0.0, 0.5, 1.0, 1.75, 2.5, 2.75, 3.0, 3.5});
  CHECK(g.metric_class == std::vector<int>{0, 1, 2, 3, 0, 1, 2, 3});
  CHECK(g.beat_times == std::vector<double>{0.0, 1.0, 2.5, 3.0, 4.0});
  CHECK(g.mean_bpm() == Approx(60.0));  // 4 beats in 4 s
}

TEST_CASE("Metric grid starts at the downbeat and classes run over the bar", "[meter]") {
  BeatList b = constant_tempo_beats(120, 0.25, 10.0);  // 0.25, 0.75, ..., 9.75
  b.times.insert(b.times.begin(), 0.1);                // a pickup beat
  b.downbeat = 1;
  const MetricGrid g = make_metric_grid(b, 4, 8);
  CHECK(g.classes() == 32);
  REQUIRE(g.cycles == 4);  // 20 beats from 0.25 s: four complete 4-beat bars
  CHECK(g.times.size() == 4 * 32);
  CHECK(g.times.front() == Approx(0.25));
  for (size_t i = 0; i < g.times.size(); ++i) {
    CHECK(g.metric_class[i] == static_cast<int>(i % 32));
    CHECK(g.times[i] == Approx(0.25 + static_cast<double>(i) * 0.5 / 8));
  }
  CHECK(g.mean_bpm() == Approx(120));
  // B = 1 is allowed: every beat is a bar.
  CHECK(make_metric_grid(b, 1, 1).cycles == 19);
}

TEST_CASE("Beat files round-trip with their downbeat", "[meter]") {
  BeatList b = constant_tempo_beats(100, 1.0, 8.0);
  b.downbeat = 2;
  const BeatList back = parse_beat_file(format_beat_file(b, 3), "rt", std::nullopt);
  CHECK(back.downbeat == 2);
  REQUIRE(back.times.size() == b.times.size());
  for (size_t i = 0; i < b.times.size(); ++i) CHECK(back.times[i] == Approx(b.times[i]).margin(1e-6));
}

TEST_CASE("Positions are interpolated at exact times", "[meter]") {
  Recording r;
  r.joint_names = {"a"};
  r.frame_rate_hz = 10;
  r.source.start_time_s = 2.0;
  r.positions = {Vec3(0, 0, 0), Vec3(1, 2, 3), Vec3(3, 2, 1)};
  std::vector<Vec3> p;
  positions_at(r, 2.05, p);
  CHECK(p[0].isApprox(Vec3(0.5, 1, 1.5)));
  positions_at(r, 2.175, p);
  CHECK(p[0].isApprox(Vec3(2.5, 2, 1.5)));
  CHECK(frame_time(r, 2) == Approx(2.2));
}

TEST_CASE("The same metrical position on another beat list", "[meter]") {
  // 1 beat/s against 2 beats/s from t = 10, two 2-beat bars there.
  const std::vector<double> from = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const std::vector<double> to = {10, 10.5, 11, 11.5, 12};
  CHECK(same_metrical_position(2.5, from, to, 2) == Approx(11.25));
  CHECK(same_metrical_position(0, from, to, 2) == Approx(10));
  // Past the two bars of `to`: wrapped by them (beat 4.5 -> 0.5).
  CHECK(same_metrical_position(4.5, from, to, 2) == Approx(10.25));
  // Before the first beat: the first interval extended, then wrapped.
  CHECK(same_metrical_position(-0.5, from, to, 2) == Approx(11.75));
  // Uneven beats: the phase inside each interval is kept.
  const std::vector<double> uneven = {0, 1, 3, 4, 6};
  CHECK(same_metrical_position(2, uneven, from, 2) == Approx(1.5));
  CHECK_THROWS(same_metrical_position(1, {0}, to, 2));
}

TEST_CASE("A beat file says which clock it is on", "[meter]") {
  BeatList b = constant_tempo_beats(120, 1.0, 3.0);
  b.clock = BeatClock::song;
  const std::string text = format_beat_file(b, 4);
  CHECK(text.rfind("# clock: song\n", 0) == 0);
  const BeatList back = parse_beat_file(text, "song.beats.txt", std::nullopt);
  CHECK(back.clock == BeatClock::song);
  CHECK(back.times == b.times);
  CHECK(parse_beat_file("# clock: motion\n0.5\n1.0\n", "m.txt", std::nullopt).clock == BeatClock::motion);
  // Old files without the header still read, on no stated clock.
  CHECK(parse_beat_file("0.5\n1.0\n", "old.txt", std::nullopt).clock == BeatClock::unstated);
  CHECK(parse_beat_file("# made by hand\n0.5\n", "old.txt", std::nullopt).clock == BeatClock::unstated);
  CHECK_THAT(beat_error("0.5\n# clock: wall\n1.0\n"),
             Catch::Contains("beats.txt:2") && Catch::Contains("'song' or 'motion'"));
}
