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
## Between BEGIN and DONE every engine error reaches the ErrorLog and is reported here, so the
## supervisor only has to read Godot's own ERROR lines outside that span.

const TestCase := preload("test_case.gd")
# Shared with the demo's self-test, which is exported alone and so keeps it in the project.
# Loaded by its path: the runner also runs in projects without it (test_godot_runner.py).
const ErrorLog := preload("../../godot_project/demo/error_log.gd")
const MARK := "@@cadenza-test"

var _log := ErrorLog.new()
var _failed := false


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
