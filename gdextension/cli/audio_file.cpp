#include "cli/audio_file.h"

#include "core/features/aubio_log.h"
#include "core/features/wav_source.h"

#ifdef _WIN32
#include <fcntl.h>
#include <io.h>
#include <process.h>
#include <sys/stat.h>
#else
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
extern char **environ;
#endif

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>
#include <vector>

namespace cadenza::cli {

using features::route_aubio_log;
using features::take_aubio_errors;
using features::WavSource;

namespace {

// A file in the temporary folder, removed when this goes.
class TemporaryFile {
public:
	explicit TemporaryFile(const std::string &suffix) {
		static std::atomic<int> count{0};
#ifdef _WIN32
		const int process = _getpid();
#else
		const int process = static_cast<int>(getpid());
#endif
		std::error_code failed;
		const std::filesystem::path folder = std::filesystem::temp_directory_path(failed);
		path_ = (failed ? std::filesystem::path(".") : folder) /
				("cadenza-" + std::to_string(process) + "-" + std::to_string(count++) + suffix);
	}
	~TemporaryFile() {
		std::error_code ignored;
		std::filesystem::remove(path_, ignored);
	}
	TemporaryFile(const TemporaryFile &) = delete;
	TemporaryFile &operator=(const TemporaryFile &) = delete;
	std::string path() const { return path_.string(); }

private:
	std::filesystem::path path_;
};

// Runs ffmpeg with `arguments`, its standard error into the file `messages`; its exit status, -1
// (errno set) when it cannot be started.
int run_ffmpeg(const std::vector<std::string> &arguments, const std::string &messages) {
#ifdef _WIN32
	// _spawnvp joins the arguments into one command line: each is quoted as the C runtime parses it.
	std::vector<std::string> quoted;
	for (const std::string &argument : arguments) {
		std::string q = "\"";
		size_t backslashes = 0;
		for (const char c : argument) {
			if (c == '\\') {
				++backslashes;
				continue;
			}
			q.append(c == '"' ? 2 * backslashes + 1 : backslashes, '\\');
			backslashes = 0;
			q += c;
		}
		q.append(2 * backslashes, '\\');
		quoted.push_back(q + "\"");
	}
	std::vector<const char *> argv;
	for (const std::string &q : quoted) {
		argv.push_back(q.c_str());
	}
	argv.push_back(nullptr);
	// The child inherits standard error: this process's points at `messages` while it runs (the CLI
	// is the one caller, and has no other thread then).
	std::fflush(stderr);
	const int saved = _dup(2), into = _open(messages.c_str(), _O_WRONLY | _O_CREAT | _O_TRUNC, _S_IREAD | _S_IWRITE);
	if (saved >= 0 && into >= 0) {
		_dup2(into, 2);
	}
	const intptr_t status = _spawnvp(_P_WAIT, "ffmpeg", argv.data());
	const int spawn_errno = errno;
	if (saved >= 0 && into >= 0) {
		_dup2(saved, 2);
	}
	if (into >= 0) {
		_close(into);
	}
	if (saved >= 0) {
		_close(saved);
	}
	errno = spawn_errno;
	return status == -1 ? -1 : static_cast<int>(status);
#else
	std::vector<char *> argv;
	for (const std::string &argument : arguments) {
		argv.push_back(const_cast<char *>(argument.c_str()));
	}
	argv.push_back(nullptr);
	posix_spawn_file_actions_t actions;
	posix_spawn_file_actions_init(&actions);
	posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
	posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
	posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, messages.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
	pid_t child = 0;
	const int failed = posix_spawnp(&child, "ffmpeg", &actions, nullptr, argv.data(), environ);
	posix_spawn_file_actions_destroy(&actions);
	if (failed != 0) {
		errno = failed;
		return -1;
	}
	int status = 0;
	while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
	}
	// posix_spawnp reports a program it cannot find as exit status 127 where it forks first.
	if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
		errno = ENOENT;
		return -1;
	}
	return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
#endif
}

// The last line of a small text file, without its end; empty if there is none.
std::string last_line(const std::string &path) {
	std::ifstream in(path);
	std::string line, last;
	while (std::getline(in, line)) {
		while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) {
			line.pop_back();
		}
		if (!line.empty()) {
			last = line;
		}
	}
	return last;
}

// Anything that is no plain PCM WAV is decoded by ffmpeg, when it is on the PATH, into a 32-bit
// float WAV of the same rate and channels; null with why in `error` otherwise.
std::unique_ptr<WavSource> decode_with_ffmpeg(
		const std::string &path, const TemporaryFile &decoded, std::string *error) {
	const TemporaryFile messages(".log");
	// file: keeps a name that starts with '-' or looks like a URL a plain file.
	const int status =
			run_ffmpeg({"ffmpeg", "-nostdin", "-hide_banner", "-loglevel", "error", "-y", "-i", "file:" + path, "-map",
							   "0:a:0", "-c:a", "pcm_f32le", "-f", "wav", "file:" + decoded.path()},
					messages.path());
	if (status == -1) {
		*error = "cannot read audio from '" + path +
				 "': it is no PCM WAV file, and other formats are decoded by ffmpeg, " +
				 (errno == ENOENT ? std::string("which is not on the PATH (install ffmpeg, or convert the file to WAV)")
								  : "which could not be started: " + std::string(std::strerror(errno)));
		return nullptr;
	}
	if (status != 0) {
		const std::string why = last_line(messages.path());
		*error = "cannot read audio from '" + path + "': ffmpeg cannot decode it (" +
				 (why.empty() ? "exit status " + std::to_string(status) : why) + ")";
		return nullptr;
	}
	std::unique_ptr<WavSource> wav = WavSource::open(decoded.path());
	if (!wav) {
		*error = "cannot read audio from '" + path + "': it holds no audio ffmpeg could decode";
	}
	return wav;
}

} // namespace

bool analyse_audio_file(const std::string &path, int64_t frame_rate, features::DeltaMode delta,
		const std::function<void(const features::Frame &)> &on_frame, const std::function<void(double)> &progress,
		AudioFileSummary *summary, std::string *error) {
	route_aubio_log();
	take_aubio_errors();
	constexpr int64_t block = features::AudioAnalyzer::offline_block;
	// Plain PCM WAV is read directly; anything else decoded by ffmpeg first.
	const TemporaryFile decoded(".wav");
	std::unique_ptr<WavSource> wav = WavSource::open(path);
	const bool direct = wav != nullptr;
	if (!direct) {
		if (!std::filesystem::is_regular_file(path)) {
			*error = "cannot read audio from '" + path + "': no such file";
			return false;
		}
		wav = decode_with_ffmpeg(path, decoded, error);
		if (!wav) {
			return false;
		}
	}
	const int64_t sample_rate = wav->sample_rate();
	const int64_t duration = wav->declared_frames();
	std::string why;
	auto analyzer = features::AudioAnalyzer::create({sample_rate, frame_rate, delta}, &why);
	if (!analyzer) {
		*error = "'" + path + "': " + why;
		return false;
	}
	AudioFileSummary result;
	result.sample_rate = sample_rate;
	auto count = [&](const features::Frame &frame) {
		++result.frames;
		on_frame(frame);
	};
	// The source downmixes to mono on the analyser's reading thread, straight into its block.
	bool ended = false;
	auto read = [&](float *mono, int64_t) -> int64_t {
		if (ended) {
			return 0;
		}
		const int64_t read = wav->read(mono, block);
		ended = read < block;
		result.samples += read;
		if (duration > 0) {
			progress(std::min(1.0, static_cast<double>(result.samples) / static_cast<double>(duration)));
		}
		return read;
	};
	analyzer->analyse_offline(1, read, count);
	result.sanitized_samples = analyzer->sanitized_samples();
	result.lookahead_frames = analyzer->lookahead_frames();
	result.window_seconds = analyzer->window_seconds();
	result.analysis_rate = analyzer->analysis_rate();
	result.hop_samples = analyzer->hop_samples();
	result.halvings = analyzer->halvings();
	result.filter_delay_seconds = analyzer->decimation_delay_seconds();
	result.onset_delay_seconds = analyzer->onset_delay_seconds();
	if (summary) {
		*summary = result;
	}
	// A file shorter than its header says was cut off: its features would be silently short.
	const int64_t declared = direct ? wav->declared_frames() : features::wav_declared_frames(path);
	if (declared > result.samples) {
		*error = "'" + path + "' is cut off: its header promises " + std::to_string(declared) + " samples, only " +
				 std::to_string(result.samples) + " are there";
		return false;
	}
	if (result.samples == 0) {
		const std::string reason = take_aubio_errors();
		*error = "'" + path + "' holds no audio" + (reason.empty() ? "" : ": " + reason);
		return false;
	}
	return true;
}

} // namespace cadenza::cli
