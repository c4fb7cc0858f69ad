extends SceneTree
## Runs GDScript test suites (scripts extending test_case.gd) and prints what happens for
## tools/godot_tests.py, which starts one Godot per suite:
##
##     godot --headless --path godot_project -s /abs/tests/godot_runner/runner.gd -- /abs/test.gd
##
## Protocol, one stdout line per event. PATH is the suite path as given (absolute: Godot changes
## into the project folder), MESSAGE a JSON string (it may hold newlines):
##     @@cadenza-test BEGIN                 the error log is installed
##     @@cadenza-test SUITE COUNT PATH      the suite loaded and has COUNT tests
##     @@cadenza-test START PATH::TEST
##     @@cadenza-test PASS PATH::TEST
##     @@cadenza-test FAIL PATH::TEST MESSAGE
##     @@cadenza-test ERROR PATH MESSAGE    a failure outside tests: load error, hook, stray error
##     @@cadenza-test DONE                  every suite ran; engine shutdown follows
## Between BEGIN and DONE every engine error reaches ErrorLog and is reported here, so the
## supervisor only has to read Godot's own ERROR lines outside that span.

const TestCase := preload("test_case.gd")
const MARK := "@@cadenza-test"

var _log := ErrorLog.new()
var _failed := false


## Collects engine errors (push_error, C++ ERR_PRINT, script errors); warnings do not fail tests.
## Godot still prints them to stderr as usual. Called from whichever thread raised the error.
class ErrorLog:
	extends Logger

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
		# Script errors (parse errors included) carry their own file and line. A C++ error is
		# more useful located at the GDScript line that led to it (frame 0 is the innermost).
		if error_type != ERROR_TYPE_SCRIPT:
			for backtrace in script_backtraces:
				if backtrace.get_frame_count() > 0:
					where = "%s:%d" % [backtrace.get_frame_file(0), backtrace.get_frame_line(0)]
					break
			where = "in %s, %s" % [function, where]
		var text := rationale if not rationale.is_empty() else code
		var kind: String = KINDS.get(error_type, "ERROR")
		var error := {
			"match": code + "\n" + rationale, "report": "%s: %s (%s)" % [kind, text, where]
		}
		_mutex.lock()
		_errors.append(error)
		_mutex.unlock()

	## The errors since the last call.
	func take() -> Array[Dictionary]:
		_mutex.lock()
		var errors := _errors
		_errors = []
		_mutex.unlock()
		return errors


func _initialize() -> void:
	OS.add_logger(_log)
	_emit("BEGIN")
	_run(OS.get_cmdline_user_args())


func _run(paths: PackedStringArray) -> void:
	# The root enters the tree after _initialize(); until then suites could not use get_tree().
	await process_frame
	if paths.is_empty():
		_error("runner.gd", "no suite paths given after --")
	for path in paths:
		await _run_suite(path)
	_report_stray("runner.gd")
	_emit("DONE")
	# Errors while shutting down go to stderr only, where the supervisor looks after DONE.
	OS.remove_logger(_log)
	quit(1 if _failed else 0)


func _run_suite(path: String) -> void:
	_report_stray(path)
	var script = load(path)
	var load_errors := _reports(_log.take())
	if script == null or not script.can_instantiate():
		var why := "\n".join(load_errors) if not load_errors.is_empty() else "cannot load"
		_error(path, "script error: " + why)
		return
	if not _extends_test_case(script):
		_error(path, "does not extend %s" % (TestCase as Script).resource_path)
		return
	if not load_errors.is_empty():
		_error(path, "\n".join(load_errors))
	var tests := _test_names(script)
	_emit("SUITE %d %s" % [tests.size(), path])

	var suite: TestCase = script.new()
	suite.name = path.get_file().get_basename()
	root.add_child(suite)
	await _run_hook(suite, path, "before_all")
	for test in tests:
		await _run_test(suite, path, test)
	await _run_hook(suite, path, "after_all")
	suite._free_autofree()
	suite.free()
	_report_stray(path)


func _run_test(suite: TestCase, path: String, test: String) -> void:
	_report_stray(path)
	var id := "%s::%s" % [path, test]
	_emit("START " + id)
	suite._reset()
	# call() so that hooks and tests may or may not be coroutines; await handles both.
	await suite.call("before_each")
	await suite.call(test)
	await suite.call("after_each")
	suite._free_autofree()
	# One frame lets deferred calls and queue_free() of this test happen inside its window.
	await process_frame
	var problems: Array[String] = suite._failures.duplicate()
	problems.append_array(_unexpected_errors(_log.take(), suite._expected_errors))
	if problems.is_empty():
		_emit("PASS " + id)
	else:
		_failed = true
		_emit("FAIL %s %s" % [id, JSON.stringify("\n".join(problems))])


func _run_hook(suite: TestCase, path: String, hook: String) -> void:
	suite._reset()
	await suite.call(hook)
	var problems: Array[String] = suite._failures.duplicate()
	problems.append_array(_reports(_log.take()))
	if not problems.is_empty():
		_error(path, "%s: %s" % [hook, "\n".join(problems)])


# Declared errors are consumed by every error that contains them; each must match at least once.
func _unexpected_errors(errors: Array[Dictionary], expected: Array[String]) -> Array[String]:
	var problems: Array[String] = []
	var seen := {}
	for error in errors:
		var matched := false
		for fragment in expected:
			if error.match.contains(fragment):
				matched = true
				seen[fragment] = true
		if not matched:
			problems.append("unexpected " + error.report)
	for fragment in expected:
		if not seen.has(fragment):
			problems.append(
				"expected an engine error containing %s; none appeared" % [JSON.stringify(fragment)]
			)
	return problems


# Errors between tests (e.g. from the previous suite's teardown) still fail the run.
func _report_stray(path: String) -> void:
	var stray := _reports(_log.take())
	if not stray.is_empty():
		_error(path, "engine error outside tests: " + "\n".join(stray))


func _test_names(script: Script) -> PackedStringArray:
	# The suite's own methods come first, in source order, then those of its base scripts; an
	# override shows up twice.
	var names := PackedStringArray()
	for method in script.get_script_method_list():
		var required: int = method.args.size() - method.default_args.size()
		if (
			method.name.begins_with("test_")
			and not method.flags & METHOD_FLAG_STATIC
			and required == 0
			and not names.has(method.name)
		):
			names.append(method.name)
	return names


func _extends_test_case(script: Script) -> bool:
	while script != null:
		if script == TestCase:
			return true
		script = script.get_base_script()
	return false


func _reports(errors: Array[Dictionary]) -> Array[String]:
	var out: Array[String] = []
	for error in errors:
		out.append(error.report)
	return out


func _error(path: String, message: String) -> void:
	_failed = true
	_emit("ERROR %s %s" % [path, JSON.stringify(message)])


func _emit(line: String) -> void:
	print(MARK, " ", line)
