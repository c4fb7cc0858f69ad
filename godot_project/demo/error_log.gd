extends Logger
## Collects engine errors (push_error, C++ ERR_PRINT, script and shader errors) from whichever
## thread raises them; warnings are not failures and are left out. Godot still prints them as
## usual. Installed with OS.add_logger() by the demo's self-test and by the GDScript test runner
## (tests/godot_runner/runner.gd, which loads this file by its path).

const KINDS := {
	ERROR_TYPE_ERROR: "ERROR",
	ERROR_TYPE_SCRIPT: "SCRIPT ERROR",
	ERROR_TYPE_SHADER: "SHADER ERROR",
}

var _mutex := Mutex.new()
var _errors: Array[Dictionary] = []


func _log_error(
	function: String,
	file: String,
	line: int,
	code: String,
	rationale: String,
	_editor_notify: bool,
	error_type: int,
	script_backtraces: Array[ScriptBacktrace]
) -> void:
	if error_type == ERROR_TYPE_WARNING:
		return
	var where := "%s:%d" % [file, line]
	# Script errors (parse errors included) carry their own file and line. A C++ error is more
	# useful located at the GDScript line that led to it (frame 0 is the innermost).
	if error_type != ERROR_TYPE_SCRIPT:
		for backtrace in script_backtraces:
			if backtrace.get_frame_count() > 0:
				where = "%s:%d" % [backtrace.get_frame_file(0), backtrace.get_frame_line(0)]
				break
		where = "in %s, %s" % [function, where]
	var text := rationale if not rationale.is_empty() else code
	var kind: String = KINDS.get(error_type, "ERROR")
	var error := {"match": code + "\n" + rationale, "report": "%s: %s (%s)" % [kind, text, where]}
	_mutex.lock()
	_errors.append(error)
	_mutex.unlock()


## The errors since the last call, oldest first: "match" is the error's code and message, to look
## for an expected error in; "report" one line saying what and where ("ERROR: text (in f, file:1)").
func take() -> Array[Dictionary]:
	_mutex.lock()
	var errors := _errors
	_errors = []
	_mutex.unlock()
	return errors
