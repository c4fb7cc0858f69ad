#include "core/performance/performance_stepper.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace cadenza::performance {

FrameSource::FrameSource() {
	static std::atomic<uint64_t> made{0};
	serial_ = made.fetch_add(1, std::memory_order_relaxed) + 1;
}

namespace {

features::Frame silence(int64_t index, int64_t frame_rate) {
	return features::Frame{index, static_cast<double>(index) / static_cast<double>(frame_rate), {}};
}

} // namespace

PerformanceStepper::PerformanceStepper(int64_t frame_rate, const gestures::GestureProfile &profile) :
		frame_rate_(frame_rate), engine_(static_cast<double>(frame_rate), profile) {}

void PerformanceStepper::set_model(std::unique_ptr<model::GestureModel> model) {
	worker_.reset();
	in_step_ = std::move(model);
	model_first_ = fed_ = next_; // it joins from the next frame, as at the start of a performance
	follows_ = model_failed_ = false;
	late_ = 0;
	join_learning();
}

void PerformanceStepper::set_model(std::unique_ptr<model::ModelWorker> model) {
	in_step_.reset();
	worker_ = std::move(model);
	model_first_ = fed_ = next_;
	follows_ = model_failed_ = false;
	late_ = 0;
	join_learning();
}

void PerformanceStepper::join_learning() {
	const std::string *model = model_bytes();
	learning_ = shares_ && started_ && source_ && model
						? shares_->learnings.join({source_->serial(), model, model_first_})
						: SharedLearnings::Share{};
}

std::string PerformanceStepper::model_failure() const {
	if (!model_failed_) {
		return learning_ ? learning_.get()->failure() : std::string(); // as the crowd's feeder saw it
	}
	if (in_step_) {
		return in_step_->failure();
	}
	return worker_ ? worker_->failure() : std::string();
}

void PerformanceStepper::restart() {
	started_ = false;
	next_ = quiet_until_ = model_first_ = fed_ = 0;
	follows_ = false;
	target_ = -1;
	source_ = nullptr;
	heard_ = own_clock_ = 0.0;
	last_frame_ = {};
	engine_.reset();
	hearing_.leave();
	learning_.leave();
	if (worker_) {
		worker_->reset();
	}
}

void PerformanceStepper::start(int64_t first, int64_t heard, int64_t model_first) {
	engine_.reset(); // at the profile as set, not gliding to it
	started_ = true;
	next_ = first;
	quiet_until_ = heard;
	model_first_ = fed_ = model_first;
	follows_ = false;
	if (in_step_) {
		in_step_->reset();
	}
	if (worker_) {
		// Performances of the same frames from the same one make the same predictions: one run.
		worker_->reset({source_ ? source_->serial() : 0, model_first});
	}
	// ...and hear the same, and make the same of the predictions.
	hearing_ =
			shares_ && source_ ? shares_->hearings.join({source_->serial(), nullptr, first}) : SharedHearings::Share{};
	join_learning();
}

int64_t PerformanceStepper::advance_to(double seconds, const FrameSource &source, EventListener *listener) {
	own_clock_ = 0.0;
	return advance(seconds, &source, nullptr, listener);
}

int64_t PerformanceStepper::advance_by(double delta, FrameMaker *maker, EventListener *listener) {
	const double at = static_cast<double>(next_) / static_cast<double>(frame_rate_);
	const double seconds = (started_ ? at + own_clock_ : 0.0) + delta;
	const int64_t stepped = advance(seconds, nullptr, maker, listener);
	own_clock_ = seconds - static_cast<double>(next_) / static_cast<double>(frame_rate_);
	return stepped;
}

int64_t PerformanceStepper::advance(
		double seconds, const FrameSource *source, FrameMaker *maker, EventListener *listener) {
	heard_ = seconds;
	// The epsilon keeps a time that is a whole number of frames (0.2 s) from flooring to the one before.
	const auto target = static_cast<int64_t>(std::floor(seconds * static_cast<double>(frame_rate_) + 1e-6));
	target_ = target;
	const auto warmup = static_cast<int64_t>(warmup_seconds * static_cast<double>(frame_rate_));
	const auto back = static_cast<int64_t>(seek_back_seconds * static_cast<double>(frame_rate_));
	const bool switched = source != source_; // other music, or music after none: a new performance
	source_ = source;
	if (!started_ || switched || target < next_ - back || target - next_ > warmup) {
		// The model joins for the warm-up's last frames only: their predictions are first needed
		// after the target, by which time the worker has made them.
		const int64_t first = std::max<int64_t>(source ? source->oldest() : 0, target - warmup);
		start(first, target, std::max(first, target - learned_latency_frames + 1));
	}
	const bool complete = source && source->finished(); // read before ready(): then every frame is there
	const int64_t available = source ? source->ready() : 0;
	// Not while the crowd's learned motion is made by another (one that follows it and has no frame
	// to step this time waits to see whether it still is).
	const bool feeds = !learned_kept(std::max(next_, model_first_)) && (!follows_ || next_ <= target);
	if (worker_ && source && feeds) {
		feed_ahead(*source);
	}
	int64_t stepped = 0;
	for (; next_ <= target; ++next_, ++stepped) {
		if (source && next_ < available) {
			step(source->frame(next_), next_ >= quiet_until_, listener);
		} else if (source && !complete) {
			break; // the analysis has not got this far yet: wait for it
		} else if (!source && maker) {
			step(maker->next_frame(), next_ >= quiet_until_, listener);
		} else {
			step(silence(next_, frame_rate_), false, listener); // past the music's end, or none
		}
	}
	if (worker_ && source && !follows_) {
		feed_ahead(*source);
	}
	return stepped;
}

void PerformanceStepper::feed_ahead(const FrameSource &source) {
	take_over_feeding();
	const int64_t until = std::min(source.ready(), std::max(next_, model_first_) + model_lookahead_frames);
	for (; fed_ < until; ++fed_) {
		features::Frame frame = source.frame(fed_);
		frame.index = fed_;
		if (!worker_->push(frame)) {
			return; // the worker is far behind: again on the next call
		}
	}
}

void PerformanceStepper::take_over_feeding() {
	if (!follows_) {
		return;
	}
	// The one that made the crowd's learned motion has gone, is behind this one (its music not
	// analysed as far when it stepped), or this one fell behind it: this one is fed from the frame
	// whose prediction it needs now, if it was not fed so far (the worker keeps what it predicted),
	// and what came of frames before that (the one that held its place, those of an earlier turn
	// at feeding) is no prediction now.
	follows_ = false;
	const int64_t needed = next_ - learned_latency_frames;
	fed_ = std::max(fed_, needed);
	worker_->take(needed - 1, &prediction_);
}

void PerformanceStepper::feed(const features::Frame &frame) {
	if (in_step_) {
		const model::JointPositions &joints = in_step_->step(frame);
		predictions_[static_cast<size_t>(next_ % (learned_latency_frames + 1))] =
				model::learned_offsets(in_step_->info(), joints);
		model_failed_ = model_failed_ || !in_step_->failure().empty();
	} else {
		features::Frame indexed = frame;
		indexed.index = next_;
		worker_->push(indexed); // refused when far behind: that prediction will be late
	}
	fed_ = next_ + 1;
}

const gestures::BodyOffsets *PerformanceStepper::take_prediction(const features::Frame &frame) {
	if (!has_model() || next_ < model_first_) {
		return nullptr;
	}
	if (fed_ == next_) {
		feed(frame);
	}
	const int64_t from = next_ - learned_latency_frames; // the frame whose prediction joins now
	if (from < model_first_) {
		return nullptr;
	}
	if (in_step_) {
		return &predictions_[static_cast<size_t>(from % (learned_latency_frames + 1))];
	}
	if (!worker_->take(from, &prediction_)) {
		++late_; // the learned part holds its latest prediction for this step
		return nullptr;
	}
	late_ += prediction_.frame_index < from;
	if (!model_failed_ && worker_->failed()) { // told before the prediction came
		model_failed_ = true;
		if (learning_) {
			learning_.get()->tell_failure(worker_->failure());
		}
	}
	return &prediction_.offsets;
}

const gestures::LearnedStep *PerformanceStepper::learned_step(const gestures::BodyOffsets *taken, double dt) {
	if (learning_ && next_ >= model_first_) {
		if (const gestures::LearnedStep *shared = learning_.get()->make(next_, taken, dt)) {
			return shared;
		}
		// Too far behind the others: it goes on by itself, from the nearest they kept.
		engine_.resume_learned(learning_.get()->oldest());
		learning_.leave();
	}
	if (taken) {
		engine_.set_learned(*taken);
	}
	return nullptr;
}

const gestures::LearnedStep *PerformanceStepper::learned_kept(int64_t index) const {
	return learning_ && index >= model_first_ ? learning_.get()->kept(index) : nullptr;
}

void PerformanceStepper::step(const features::Frame &frame, bool heard, EventListener *listener) {
	const double dt = 1.0 / static_cast<double>(frame_rate_);
	// Made by another of the crowd: nothing to feed the model or take from it.
	const gestures::LearnedStep *learned = learned_kept(next_);
	if (!learned && follows_ && worker_ && source_) {
		feed_ahead(*source_);
	}
	follows_ = learned != nullptr;
	if (follows_ && worker_ && fed_ == next_ && next_ == model_first_) {
		// Its first frame holds its place in the model's stream, which lives while any of its
		// characters does, for the one that takes over from the one feeding it.
		feed(frame);
	}
	learned = learned ? learned : learned_step(take_prediction(frame), dt);
	const gestures::HeardFrame *shared = hearing_ ? hearing_.get()->at(next_, frame, dt) : nullptr;
	if (hearing_ && !shared) {
		hearing_.leave(); // too far behind the others: it hears on by itself from this frame
	}
	engine_.step(frame, shared, learned);
	last_frame_ = frame;
	if (heard && listener) {
		listener->heard(engine_.events());
	}
}

gestures::BodyOffsets PerformanceStepper::pose() const {
	// One frame behind the features: the last step is the frame at next_ - 1.
	return engine_.offsets_at(
			engine_.time() - (static_cast<double>(next_) / static_cast<double>(frame_rate_) - heard_));
}

} // namespace cadenza::performance
