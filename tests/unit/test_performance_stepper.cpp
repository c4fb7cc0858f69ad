// The performance stepper (core/performance/performance_stepper.h) on a click track analysed by the
// real feature engine: where the music is decides the pose, seeks included; the learned part joins
// learned_latency_frames after its frame, whether the model runs in step or on its worker.
#include "allocation_counter.h"
#include "core/performance/performance_stepper.h"
#include "gesture_test_music.h"

#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

using namespace cadenza;
using performance::FrameList;
using performance::PerformanceStepper;

namespace {

constexpr double seconds = 10.0;
constexpr int fps = 60; // display frames a second

std::unique_ptr<model::GestureModel> shipped_model() {
	const auto path =
			std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "models" / "default.onnx";
	std::string error;
	auto model = model::GestureModel::load_file(path.string(), &error);
	REQUIRE_MESSAGE(model, error);
	return model;
}

const FrameList &clicks() {
	static const FrameList frames(test::analyse(test::click_track(120.0, seconds)));
	return frames;
}

PerformanceStepper stepper(bool with_model) {
	PerformanceStepper made;
	made.set_length(seconds);
	if (with_model) {
		made.set_model(shipped_model());
	}
	return made;
}

// How far apart two performances' poses are now: the largest difference of a joint's rotation, rad.
float poses_apart(const PerformanceStepper &a, const PerformanceStepper &b) {
	float apart = 0.0f;
	for (size_t j = 0; j < body::joint_count; ++j) {
		apart = std::max(apart, (a.pose().rotation[j] - b.pose().rotation[j]).length());
	}
	return apart;
}

// The clicks, of which only the first `made` frames are analysed yet.
struct GrowingClicks final : performance::FrameSource {
	explicit GrowingClicks(int64_t made) : made(made) {}
	int64_t made;
	int64_t ready() const override { return made; }
	int64_t oldest() const override { return 0; }
	const features::Frame &frame(int64_t i) const override { return clicks().frame(i); }
	bool finished() const override { return false; }
};

// Two performers with other profiles, the model on its worker, sharing through `shares`; and
// their twins, the model in step, sharing nothing.
void two_on_the_worker_and_twins(performance::CrowdShares &shares, std::vector<PerformanceStepper> &crowd,
		std::vector<PerformanceStepper> &twins) {
	for (const auto &profile : {gestures::GestureProfile{}, *gestures::preset("exaggerated")}) {
		crowd.emplace_back(100, profile);
		crowd.back().set_model(std::make_unique<model::ModelWorker>(shipped_model()));
		crowd.back().share_with(&shares);
		twins.emplace_back(100, profile);
		twins.back().set_model(shipped_model());
	}
}

// The poses at display frames `from` to `to` (inclusive) of `fps`, advancing to each in turn.
std::vector<gestures::BodyOffsets> play(PerformanceStepper &s, int from, int to) {
	std::vector<gestures::BodyOffsets> poses;
	for (int n = from; n <= to; ++n) {
		s.advance_to(static_cast<double>(n) / fps, clicks());
		poses.push_back(s.pose());
	}
	return poses;
}

bool same(const std::vector<gestures::BodyOffsets> &a, const std::vector<gestures::BodyOffsets> &b) {
	if (a.size() != b.size()) {
		return false;
	}
	for (size_t k = 0; k < a.size(); ++k) {
		if (a[k].rotation != b[k].rotation || !(a[k].root_position == b[k].root_position)) {
			return false;
		}
	}
	return true;
}

float largest_rotation(const std::vector<gestures::BodyOffsets> &poses) {
	float largest = 0.0f;
	for (const gestures::BodyOffsets &pose : poses) {
		for (const Vec3 &r : pose.rotation) {
			largest = std::max(largest, r.length());
		}
	}
	return largest;
}

} // namespace

TEST_CASE("a seek forward, back or to the end gives the pose of a performance that started there") {
	for (const bool with_model : {false, true}) {
		CAPTURE(with_model);
		// Played from the start to 3 s, then seeks: forward to 7 s, back to 4 s, to the end.
		PerformanceStepper seeking = stepper(with_model);
		play(seeking, 0, 3 * fps);
		for (const double to : {7.0, 4.0, seconds}) {
			CAPTURE(to);
			const int first = static_cast<int>(std::lround(to * fps));
			const int last = std::min(first + fps, static_cast<int>(seconds * fps) + fps / 2);
			const std::vector<gestures::BodyOffsets> after_seek = play(seeking, first, last);
			PerformanceStepper fresh = stepper(with_model); // its first position is `to`
			CHECK(same(after_seek, play(fresh, first, last)));
			CHECK(largest_rotation(after_seek) > 0.01f); // the poses compared are gestures, not rest
		}
	}
}

TEST_CASE("a small step back is waited out, not a seek; a step ahead past the warm-up is one") {
	PerformanceStepper s = stepper(false);
	play(s, 0, 2 * fps);
	const int64_t next = s.next_frame();
	s.advance_to(2.0 - 0.1, clicks()); // the heard position wobbling back by 100 ms
	CHECK(s.next_frame() == next);
	const gestures::BodyOffsets held = s.pose();
	s.advance_to(2.0, clicks());
	CHECK(s.next_frame() == next); // nothing stepped twice
	CHECK(s.pose().rotation == held.rotation);
	s.advance_to(2.0 + PerformanceStepper::warmup_seconds + 0.5, clicks());
	PerformanceStepper fresh = stepper(false);
	fresh.advance_to(2.0 + PerformanceStepper::warmup_seconds + 0.5, clicks());
	CHECK(s.pose().rotation == fresh.pose().rotation);
}

TEST_CASE("the learned part mixed at a frame is the model's prediction from learned_latency_frames before") {
	// The stepper at the bake's rate of one pose a frame against the engine stepped by hand.
	PerformanceStepper s = stepper(true);
	auto model = shipped_model(); // a second character of the same session, from its rest
	gestures::GestureEngine engine;
	engine.set_performance_length(seconds);
	std::vector<gestures::BodyOffsets> predictions;
	for (int64_t i = 0; i < 300; ++i) {
		const features::Frame &frame = clicks().frame(i);
		predictions.push_back(model::learned_offsets(model->info(), model->step(frame)));
		if (i >= PerformanceStepper::learned_latency_frames) {
			engine.set_learned(predictions[static_cast<size_t>(i - PerformanceStepper::learned_latency_frames)]);
		}
		engine.step(frame);
		s.advance_to(static_cast<double>(i) / 100.0, clicks());
		REQUIRE(s.engine().offsets().rotation == engine.offsets().rotation);
	}
	CHECK(largest_rotation({engine.offsets()}) > 0.0f);
}

TEST_CASE("the model on its worker gives the poses of the model in step, at 30, 60 and 144 fps") {
	for (const int rate : {30, 60, 144}) {
		CAPTURE(rate);
		PerformanceStepper in_step = stepper(true);
		PerformanceStepper on_worker = stepper(false);
		on_worker.set_model(std::make_unique<model::ModelWorker>(shipped_model()));
		float apart = 0.0f;
		for (int n = 0; n <= static_cast<int>(4.0 * rate); ++n) {
			const double t = static_cast<double>(n) / rate;
			in_step.advance_to(t, clicks());
			on_worker.advance_to(t, clicks());
			for (size_t j = 0; j < body::joint_count; ++j) {
				apart = std::max(apart, (in_step.pose().rotation[j] - on_worker.pose().rotation[j]).length());
			}
			// A display frame's time: the worker runs meanwhile (a stream's frames go to it ahead).
			std::this_thread::sleep_for(std::chrono::milliseconds(2));
		}
		MESSAGE("model on its worker at " << rate << " fps: " << on_worker.late_predictions()
										  << " late predictions, poses " << apart << " rad apart at most");
		CHECK(on_worker.late_predictions() == 0);
		CHECK(apart == 0.0f);
	}
}

TEST_CASE("a crowd of one music, started on one frame, steps the model and its learned motion once, each as alone") {
	// Three profiles on one worker's batch, sharing one learned motion (performance/shared_learning.h),
	// with a fourth that starts later (another performance): every pose is its in-step twin's, and
	// the batch steps one stream for the three, two with the fourth; the crowd makes one learned
	// motion, two with the fourth. Only the first of the crowd feeds the model; when it goes, the
	// next takes over, fed from the frame it needs (the worker kept its predictions), so its pose
	// stays its twin's but for a prediction or two late at the handover. A fifth, from the crowd's
	// first frame but slower (a second player of the same music at half speed), shares until the
	// crowd is further ahead than the motions kept, then goes on by itself and keeps moving.
	const std::vector<gestures::GestureProfile> profiles = {
			gestures::GestureProfile{}, *gestures::preset("exaggerated"), *gestures::preset("rhythmic")};
	performance::CrowdShares shares;
	const auto on_worker = [&](const gestures::GestureProfile &profile) {
		PerformanceStepper performer(100, profile);
		performer.set_length(seconds);
		performer.set_model(std::make_unique<model::ModelWorker>(shipped_model()));
		performer.share_with(&shares);
		return performer;
	};
	const auto in_step = [&](const gestures::GestureProfile &profile) {
		PerformanceStepper twin(100, profile);
		twin.set_length(seconds);
		twin.set_model(shipped_model());
		return twin;
	};
	std::vector<PerformanceStepper> crowd, twins;
	for (const auto &profile : profiles) {
		crowd.push_back(on_worker(profile));
		twins.push_back(in_step(profile));
	}
	PerformanceStepper late = on_worker({}), late_twin = in_step({});
	PerformanceStepper behind = on_worker({}), behind_twin = in_step({});
	float apart = 0.0f, apart_after_handover = 0.0f, moved = 0.0f, behind_moved = 0.0f;
	bool handed_over = false;
	int streams_alone = 0, streams_with_late = 0, learned_alone = 0, learned_with_late = 0;
	bool all_shared = true;
	double behind_shared_at = -1.0;
	long allocated = 0; // by this thread, in the crowd's advances after their first
	const auto compare = [&](const PerformanceStepper &a, const PerformanceStepper &b) {
		float &worst = handed_over && &a != &late && &a != &behind ? apart_after_handover : apart;
		worst = std::max(worst, poses_apart(a, b));
		moved = std::max(moved, largest_rotation({a.pose()}));
	};
	for (int n = 0; n <= 6 * fps; ++n) {
		const double t = static_cast<double>(n) / fps;
		if (n == 4 * fps) { // the one that fed the model for the crowd goes
			crowd.erase(crowd.begin());
			twins.erase(twins.begin());
			handed_over = true;
		}
		for (size_t k = 0; k < crowd.size(); ++k) {
			const long before = test::thread_allocations();
			crowd[k].advance_to(t, clicks());
			allocated += n > 0 ? test::thread_allocations() - before : 0;
			twins[k].advance_to(t, clicks());
			compare(crowd[k], twins[k]);
			all_shared = all_shared && crowd[k].learning_shared();
		}
		behind.advance_to(0.5 * t, clicks());
		behind_twin.advance_to(0.5 * t, clicks());
		if (behind.learning_shared()) {
			compare(behind, behind_twin);
			behind_shared_at = t;
		} else {
			for (const Vec3 &r : behind.pose().rotation) {
				behind_moved = std::max(behind_moved, r.length());
			}
		}
		if (n == fps) {
			streams_alone = crowd[0].model_streams();
			learned_alone = shares.learnings.in_use();
		}
		if (n >= fps && n <= 3 * fps) { // from a second in: its own performance, on its own frame
			late.advance_to(t + 0.5, clicks());
			late_twin.advance_to(t + 0.5, clicks());
			compare(late, late_twin);
		}
		if (n == 2 * fps) {
			streams_with_late = crowd[0].model_streams();
			learned_with_late = shares.learnings.in_use();
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(2)); // the worker runs meanwhile
	}
	MESSAGE("a crowd of 3 on one music: " << streams_alone << " stream(s) and " << learned_alone
										  << " learned motion(s), " << streams_with_late << " and " << learned_with_late
										  << " with a performance started later; poses " << apart
										  << " rad apart; the slower one shared until " << behind_shared_at << " s");
	CHECK(streams_alone == 1);
	CHECK(learned_alone == 1);
	CHECK(streams_with_late >= 2); // the worker's batch may step the slower one's stream apart by then
	CHECK(learned_with_late == 2);
	CHECK(all_shared);
	CHECK(allocated == 0);
	CHECK(apart == 0.0f);
	MESSAGE("after the handover: poses " << apart_after_handover << " rad apart, " << crowd[0].late_predictions()
										 << " prediction(s) late");
	CHECK(apart_after_handover < 1e-3f);
	CHECK(crowd[0].late_predictions() <= 4);
	CHECK(moved > 0.01f);
	CHECK(behind_shared_at > 4.0);
	CHECK(behind_shared_at < 5.5);
	CHECK(behind_moved > 0.01f);
	CHECK(crowd[1].late_predictions() == 0);
	crowd.clear();
	late = PerformanceStepper(100);
	behind = PerformanceStepper(100);
	CHECK(shares.learnings.in_use() == 0); // the motions left are free for other streams
}

// Only the one that makes a crowd's learned motion feeds the model; the others feed the frame
// that holds their place in its stream, and nothing more, whatever the display's rate (at 144 fps
// most display frames step no feature frame, which is no reason to take over).
TEST_CASE("of a crowd sharing its learned motion only the first feeds the model, at 30, 60 and 144 fps") {
	for (const int rate : {30, 60, 144}) {
		CAPTURE(rate);
		performance::CrowdShares shares;
		std::vector<PerformanceStepper> crowd;
		for (int k = 0; k < 3; ++k) {
			crowd.emplace_back(100);
			crowd.back().set_model(std::make_unique<model::ModelWorker>(shipped_model()));
			crowd.back().share_with(&shares);
		}
		PerformanceStepper twin(100);
		twin.set_model(shipped_model());
		float apart = 0.0f;
		for (int n = 0; n <= 3 * rate; ++n) {
			const double t = static_cast<double>(n) / rate;
			for (auto &performer : crowd) {
				performer.advance_to(t, clicks());
			}
			twin.advance_to(t, clicks());
			for (const auto &performer : crowd) {
				apart = std::max(apart, poses_apart(performer, twin));
			}
			std::this_thread::sleep_for(std::chrono::milliseconds(2)); // the worker runs meanwhile
		}
		MESSAGE(rate << " fps: frames fed " << crowd[0].frames_fed() << ", " << crowd[1].frames_fed() << ", "
					 << crowd[2].frames_fed() << "; poses " << apart << " rad from the twin's");
		CHECK(crowd[0].frames_fed() >= 300);
		CHECK(crowd[1].frames_fed() <= 1);
		CHECK(crowd[2].frames_fed() <= 1);
		CHECK(apart == 0.0f);
	}
}

// A model that fails for a crowd's stream fails for every one of it: the ones that take no
// prediction of their own are told by the one that feeds the model, so each character's node
// reports it (its Output line and configuration warning), not only the first's.
TEST_CASE("a crowd sharing its learned motion is told, each of it, when the model fails") {
	const auto path = std::filesystem::path(__FILE__).parent_path() / "data" / "models" / "poisoned.onnx";
	std::string error;
	performance::CrowdShares shares;
	std::vector<PerformanceStepper> crowd;
	for (int k = 0; k < 3; ++k) {
		auto model = model::GestureModel::load_file(path.string(), &error);
		REQUIRE_MESSAGE(model, error);
		crowd.emplace_back(100);
		crowd.back().set_model(std::make_unique<model::ModelWorker>(std::move(model)));
		crowd.back().share_with(&shares);
	}
	for (int n = 0; n <= 2 * fps; ++n) {
		for (auto &performer : crowd) {
			performer.advance_to(static_cast<double>(n) / fps, clicks());
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(2)); // the worker runs meanwhile
	}
	for (const auto &performer : crowd) {
		CHECK(performer.learning_shared());
		CHECK(performer.model_failure() == "the model predicted a value that is not a finite number within its bounds");
	}
	CHECK(crowd[1].frames_fed() <= 1);
}

// Music that loops starts its performances again on its first frame, which the first pass's
// hearing and learned motion have long left behind: the crowd must share a new hearing and
// learned motion from there, each performer moving exactly as its twin, rather than each finding
// the old ones of the same first frame, hearing alone and taking up a learned motion seconds
// away from its music.
TEST_CASE("a crowd whose music loops shares its hearing and learned motion again from the start") {
	performance::CrowdShares shares;
	std::vector<PerformanceStepper> crowd, twins;
	two_on_the_worker_and_twins(shares, crowd, twins);
	float apart = 0.0f, moved = 0.0f;
	bool shared_again = true;
	for (const int pass : {0, 1}) {
		for (int n = 0; n <= 4 * fps; ++n) {
			const double t = static_cast<double>(n) / fps;
			for (size_t k = 0; k < crowd.size(); ++k) {
				crowd[k].advance_to(t, clicks());
				twins[k].advance_to(t, clicks());
				apart = std::max(apart, poses_apart(crowd[k], twins[k]));
				moved = std::max(moved, largest_rotation({crowd[k].pose()}));
				if (pass == 1) {
					shared_again = shared_again && crowd[k].hearing_shared() && crowd[k].learning_shared();
				}
			}
			std::this_thread::sleep_for(std::chrono::milliseconds(2)); // the worker runs meanwhile
		}
	}
	MESSAGE("a crowd of 2 played twice from the start: poses " << apart << " rad from their twins', "
															   << crowd[0].late_predictions() << " prediction(s) late");
	CHECK(shared_again);
	CHECK(shares.hearings.in_use() == 1);
	CHECK(shares.learnings.in_use() == 1);
	CHECK(apart == 0.0f);
	CHECK(moved > 0.01f);
	CHECK(crowd[0].late_predictions() == 0);
}

// Live music is analysed as it comes: within one display frame the first of a crowd may find fewer
// frames analysed than one stepped after it, which then makes the crowd's learned motion for the
// frames it reaches first, feeding the model from there, until the first is ahead again. Turns
// that change every display frame must still give each the motion of its twin (a prediction of an
// earlier frame taken for a later one, or one of the turns' frames not fed, would move it apart).
TEST_CASE("a crowd whose music is analysed as it plays shares its learned motion as turns change") {
	GrowingClicks live(0);
	performance::CrowdShares shares;
	std::vector<PerformanceStepper> crowd, twins;
	two_on_the_worker_and_twins(shares, crowd, twins);
	float apart = 0.0f, moved = 0.0f;
	bool shared = true;
	for (int n = 1; n <= 5 * fps; ++n) {
		const double t = static_cast<double>(n) / fps;
		const auto analysed = static_cast<int64_t>(t * 100.0) + 1;
		for (size_t k = 0; k < crowd.size(); ++k) {
			// The first finds the frame it is to reach not analysed yet on every other display frame.
			live.made = k == 0 && n % 2 == 0 ? analysed - 2 : analysed;
			crowd[k].advance_to(t, live);
			twins[k].advance_to(t, live);
			shared = shared && crowd[k].learning_shared();
		}
		for (size_t k = 0; n > 2 * fps && k < crowd.size(); ++k) {
			apart = std::max(apart, poses_apart(crowd[k], twins[k]));
			moved = std::max(moved, largest_rotation({crowd[k].pose()}));
		}
		std::this_thread::sleep_for(std::chrono::milliseconds(2)); // the worker runs meanwhile
	}
	MESSAGE("turns every display frame: poses " << apart << " rad from their twins', "
												<< crowd[0].late_predictions() + crowd[1].late_predictions()
												<< " prediction(s) late");
	CHECK(shared);
	CHECK(apart < 2e-3f);
	CHECK(moved > 0.01f);
}

// A crowd hears its music once a frame (performance/shared_hearing.h); each performer's dynamics
// still make their own of it. Performers with other dynamics (absolute levels, another loud_db)
// and profiles, sharing one hearing, must move exactly as each does alone, from their warm-up on;
// one that starts later hears from its own first frame; one left behind by more than the frames
// kept hears on alone.
TEST_CASE("a crowd sharing one hearing moves each performer exactly as alone, allocating nothing") {
	gestures::GestureProfile absolute;
	absolute.dynamics.relative = 0.0f;
	absolute.dynamics.loud_db = -20.0f;
	const std::vector<gestures::GestureProfile> profiles = {
			gestures::GestureProfile{}, *gestures::preset("exaggerated"), *gestures::preset("rhythmic"), absolute};
	performance::CrowdShares shares;
	const performance::SharedHearings &hearings = shares.hearings;
	std::vector<PerformanceStepper> crowd, alone;
	for (const auto &profile : profiles) {
		crowd.emplace_back(100, profile);
		crowd.back().share_with(&shares);
		alone.emplace_back(100, profile);
	}
	PerformanceStepper late(100, absolute), late_alone(100, absolute), behind(100), behind_alone(100);
	late.share_with(&shares);
	behind.share_with(&shares);
	float apart = 0.0f, moved = 0.0f, behind_moved = 0.0f;
	int hearings_alone = 0, hearings_with_late = 0;
	bool all_shared = true;
	double behind_shared_at = -1.0; // the last time it shared the crowd's hearing
	long allocated = 0;				// by this thread, in the crowd's advances after their first
	const auto compare = [&](const PerformanceStepper &a, const PerformanceStepper &b) {
		for (size_t j = 0; j < body::joint_count; ++j) {
			apart = std::max(apart, (a.pose().rotation[j] - b.pose().rotation[j]).length());
			moved = std::max(moved, a.pose().rotation[j].length());
		}
		apart = std::max(apart, (a.pose().root_position - b.pose().root_position).length());
	};
	for (int n = 0; n <= 6 * fps; ++n) {
		const double t = static_cast<double>(n) / fps;
		for (size_t k = 0; k < crowd.size(); ++k) {
			// The crowd starts 2.5 s into the music: each steps through its warm-up on its first advance.
			const long before = test::thread_allocations();
			crowd[k].advance_to(t + 2.5, clicks());
			allocated += n > 0 ? test::thread_allocations() - before : 0;
			alone[k].advance_to(t + 2.5, clicks());
			compare(crowd[k], alone[k]);
			all_shared = all_shared && crowd[k].hearing_shared();
		}
		// From the crowd's first frame, but slower (a second player of the same stream, at half speed):
		// the crowd is soon further ahead of it than the hearings kept.
		behind.advance_to(2.5 + 0.5 * t, clicks());
		behind_alone.advance_to(2.5 + 0.5 * t, clicks());
		if (behind.hearing_shared()) {
			compare(behind, behind_alone);
			behind_shared_at = t;
		} else {
			for (const Vec3 &r : behind.pose().rotation) {
				behind_moved = std::max(behind_moved, r.length());
			}
		}
		if (n == fps) {
			hearings_alone = hearings.in_use();
		}
		if (n >= fps) { // from a second in, 5 s ahead: its own performance, from its own first frame
			late.advance_to(t + 5.0, clicks());
			late_alone.advance_to(t + 5.0, clicks());
			compare(late, late_alone);
		}
		if (n == 2 * fps) {
			hearings_with_late = hearings.in_use();
		}
	}
	MESSAGE("a crowd of " << crowd.size() << " and a slower performance on one music: " << hearings_alone
						  << " hearing(s), " << hearings_with_late << " with a performance started later; poses "
						  << apart << " rad apart");
	CHECK(all_shared);
	CHECK(hearings_alone == 1);
	CHECK(hearings_with_late == 2);
	CHECK(allocated == 0);
	CHECK(apart == 0.0f);
	CHECK(moved > 0.01f);
	// It shared until the crowd was more than the frames kept ahead (2.56 s at t = 5.1 s), then
	// heard on alone, and went on moving.
	MESSAGE("the slower performance shared the crowd's hearing until " << behind_shared_at << " s");
	CHECK(behind_shared_at > 4.0);
	CHECK(behind_shared_at < 5.5);
	CHECK(behind_moved > 0.01f);
	crowd.clear();
	late = PerformanceStepper(100);
	behind = PerformanceStepper(100);
	CHECK(hearings.in_use() == 0); // the hearings left are free for other music
}

TEST_CASE("past a finished source's end the music is silence; where a source has no frames yet it waits") {
	PerformanceStepper s = stepper(false);
	s.advance_to(seconds + 1.0, clicks());
	CHECK(s.caught_up());
	CHECK(s.last_frame().values == features::Frame{}.values);

	GrowingClicks growing(50); // a source whose frames are not all made yet
	PerformanceStepper waiting = stepper(false);
	waiting.advance_to(1.0, growing);
	CHECK_FALSE(waiting.caught_up());
	CHECK(waiting.next_frame() == 50);
	growing.made = 200;
	waiting.advance_to(1.0, growing);
	CHECK(waiting.caught_up());
	PerformanceStepper whole = stepper(false);
	whole.advance_to(1.0, clicks());
	CHECK(waiting.pose().rotation == whole.pose().rotation);
}

TEST_CASE("with no music the performance's own clock runs through silence") {
	PerformanceStepper s = stepper(false);
	for (int n = 0; n < 90; ++n) {
		s.advance_by(1.0 / 60.0, nullptr);
	}
	CHECK(s.next_frame() == 151);									 // at 1.5 s: frames 0 to 150 stepped
	CHECK(s.engine().offsets()[body::Joint::Chest].length() > 0.0f); // breathing
}

TEST_CASE("other music starts a performance at its position, as after silence") {
	PerformanceStepper s = stepper(false);
	for (int n = 0; n < 30; ++n) {
		s.advance_by(1.0 / 60.0, nullptr); // half a second of silence: the character breathes
	}
	const FrameList other(test::analyse(test::click_track(90.0, 3.0)));
	for (int n = 0; n <= 60; ++n) {
		s.advance_to(static_cast<double>(n) / 60.0, clicks()); // the music starts: at 0, not where the silence was
	}
	PerformanceStepper fresh = stepper(false);
	for (int n = 0; n <= 60; ++n) {
		fresh.advance_to(static_cast<double>(n) / 60.0, clicks());
	}
	CHECK(s.pose().rotation == fresh.pose().rotation);
	s.advance_to(1.0, other); // another stream at the same position: anew, with its warm-up
	PerformanceStepper on_other = stepper(false);
	on_other.advance_to(1.0, other);
	CHECK(s.pose().rotation == on_other.pose().rotation);
}

// The per-frame path, as the node runs it every display frame, allocates nothing: the gesture
// engine's step with the learned offsets and a gliding profile, and the stepper's advance with no
// model, with the model on its worker (whose onnxruntime runs allocate on their own thread, so this
// thread's allocations are counted), through a seek, and on the own clock with live frames.
namespace {

constexpr double warm_up_seconds = 1.0; // a performance's first frames size nothing, but let it start

class LiveFrames : public performance::FrameMaker {
public:
	explicit LiveFrames(const FrameList &frames) : frames_(frames) {}
	features::Frame next_frame() override {
		const features::Frame &frame = frames_.frame(next_ % frames_.ready());
		++next_;
		return frame;
	}

private:
	const FrameList &frames_;
	int64_t next_ = 0;
};

} // namespace

TEST_CASE("the gesture engine's step allocates nothing, with learned offsets and a gliding profile") {
	gestures::GestureEngine engine(100.0, gestures::GestureProfile{});
	const FrameList &frames = clicks();
	const auto exaggerated = gestures::preset("exaggerated");
	REQUIRE(exaggerated);
	gestures::BodyOffsets learned;
	long allocated = 0;
	for (int64_t k = 0; k < frames.ready(); ++k) {
		if (k == frames.ready() / 4) {
			engine.set_profile(*exaggerated); // the gestures glide to it over the next frames
		}
		learned[body::Joint::Head] = {0.01f * static_cast<float>(k % 7), 0.0f, 0.0f};
		const long before = test::allocations();
		engine.set_learned(learned);
		engine.step(frames.frame(k));
		allocated += test::allocations() - before;
	}
	CHECK(allocated == 0);
}

TEST_CASE("the stepper's advance allocates nothing on the caller's thread, with and without a model") {
	for (const bool with_model : {false, true}) {
		CAPTURE(with_model);
		PerformanceStepper s = stepper(false);
		if (with_model) {
			s.set_model(std::make_unique<model::ModelWorker>(shipped_model()));
		}
		const int warm = static_cast<int>(warm_up_seconds * fps);
		play(s, 0, warm);
		long allocated = 0;
		for (int n = warm + 1; n <= static_cast<int>(seconds * fps); ++n) {
			const double t = n == warm + fps ? 0.5 : static_cast<double>(n) / fps; // one seek back
			const long before = test::thread_allocations();
			s.advance_to(t, clicks());
			allocated += test::thread_allocations() - before;
		}
		CHECK(allocated == 0);
	}
}

TEST_CASE("the stepper's own clock through live frames allocates nothing") {
	PerformanceStepper s = stepper(false);
	LiveFrames live(clicks());
	const double display_frame = 1.0 / fps;
	for (int n = 0; n < static_cast<int>(warm_up_seconds * fps); ++n) {
		s.advance_by(display_frame, &live);
	}
	const long before = test::thread_allocations();
	for (int n = 0; n < static_cast<int>(4.0 * fps); ++n) {
		s.advance_by(display_frame, &live);
		s.advance_by(display_frame, nullptr); // and through silence
	}
	CHECK(test::thread_allocations() == before);
}
