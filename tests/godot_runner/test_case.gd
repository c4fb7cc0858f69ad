extends Node
## Base class of Cadenza's GDScript test suites, in the style of GUT.
##
##     extends "../godot_runner/test_case.gd"
##
##     func test_sum():
##         assert_eq(1 + 1, 2)
##
## runner.gd calls every `test_*` method in source order, with the hooks around it. A failed
## assertion records a failure and the test goes on, as in GUT. Suites live outside res://, so this
## script has no class_name (the global class cache only covers res://); extend it by path.

# Types whose components can be read as value[i].
const _VECTOR_SIZES := {
	TYPE_VECTOR2: 2,
	TYPE_VECTOR2I: 2,
	TYPE_VECTOR3: 3,
	TYPE_VECTOR3I: 3,
	TYPE_VECTOR4: 4,
	TYPE_VECTOR4I: 4,
	TYPE_QUATERNION: 4,
	TYPE_COLOR: 4,
}

# Failures of the current test (or hook), each "what went wrong (file:line)".
var _failures: Array[String] = []
# Fragments of engine errors the current test declared with expect_engine_error().
var _expected_errors: Array[String] = []
var _autofree: Array = []


func before_all() -> void:
	pass


func after_all() -> void:
	pass


func before_each() -> void:
	pass


func after_each() -> void:
	pass


# --- assertions ---------------------------------------------------------------------------------


func assert_eq(got, expected, msg := "") -> void:
	if not _equal(got, expected):
		_fail("expected %s, got %s" % [_repr(expected), _repr(got)], msg)


func assert_ne(got, not_expected, msg := "") -> void:
	if _equal(got, not_expected):
		_fail("expected anything but %s" % _repr(not_expected), msg)


## Passes when every component of `got` is within `tolerance` (inclusive) of `expected`. Works for
## numbers, Vector2/3/4(i), Quaternion, Color and arrays of numbers; `tolerance` is a number or a
## value of the same kind (one tolerance per component). Quaternions compare component-wise, so
## q and -q (the same rotation) differ.
func assert_almost_eq(got, expected, tolerance, msg := "") -> void:
	var a = _components(got)
	var b = _components(expected)
	var t = _components(tolerance)
	if a == null or b == null or t == null or a.size() != b.size():
		_fail("cannot compare %s with %s component-wise" % [_repr(got), _repr(expected)], msg)
		return
	if t.size() == 1:
		t.resize(a.size())
		t.fill(t[0])
	if t.size() != a.size():
		_fail("tolerance %s does not match %s" % [_repr(tolerance), _repr(expected)], msg)
		return
	for i in a.size():
		# Written so that NaN fails: every comparison with NaN is false.
		if not absf(a[i] - b[i]) <= t[i]:
			_fail(
				"expected %s within %s, got %s" % [_repr(expected), _repr(tolerance), _repr(got)],
				msg
			)
			return


func assert_true(got, msg := "") -> void:
	if not (got is bool and got):
		_fail("expected true, got %s" % _repr(got), msg)


func assert_false(got, msg := "") -> void:
	if not (got is bool and not got):
		_fail("expected false, got %s" % _repr(got), msg)


func assert_null(got, msg := "") -> void:
	if got != null:
		_fail("expected null, got %s" % _repr(got), msg)


func assert_not_null(got, msg := "") -> void:
	if got == null:
		_fail("expected a value, got null", msg)


## Array, Packed*Array or Dictionary (keys) containing `value`, or String containing a substring.
func assert_has(container, value, msg := "") -> void:
	var found := false
	if container is String or container is StringName:
		found = (value is String or value is StringName) and String(container).contains(value)
	elif container is Array or container is Dictionary or _is_packed_array(container):
		found = container.has(value)
	else:
		_fail("%s is not a container" % _repr(container), msg)
		return
	if not found:
		_fail("expected %s to contain %s" % [_repr(container), _repr(value)], msg)


func fail_test(msg: String) -> void:
	_fail(msg, "")


## Declares that the current test triggers an engine error (push_error, ERR_PRINT in C++, a script
## error) whose text contains `fragment`. The test fails if no such error appears; errors that
## match are not failures.
func expect_engine_error(fragment: String) -> void:
	_expected_errors.append(fragment)


# --- helpers for tests --------------------------------------------------------------------------


## Adds `node` under this suite (so it is inside the SceneTree) and frees it after the test.
func add_child_autofree(node: Node) -> Node:
	add_child(node)
	_autofree.append(node)
	return node


## Frees `object` (not a RefCounted) after the test.
func autofree(object: Object) -> Object:
	_autofree.append(object)
	return object


func wait_frames(count := 1) -> void:
	for i in count:
		await get_tree().process_frame


## `seconds` of game time in frames the test steps, `fps` a second, instead of waiting on the clock:
## each skeleton's modifiers advance by the frame's delta (in manual mode for the while), and
## `each_frame` is called with the delta before each frame.
func step_skeletons(
	skeletons: Array[Skeleton3D], seconds: float, each_frame := Callable(), fps := 60
) -> void:
	var modes := skeletons.map(func(skeleton): return skeleton.modifier_callback_mode_process)
	for skeleton in skeletons:
		skeleton.modifier_callback_mode_process = Skeleton3D.MODIFIER_CALLBACK_MODE_PROCESS_MANUAL
	for frame in roundi(seconds * fps):
		if each_frame.is_valid():
			each_frame.call(1.0 / fps)
		for skeleton in skeletons:
			skeleton.advance(1.0 / fps)
		await get_tree().process_frame
	for k in skeletons.size():
		skeletons[k].modifier_callback_mode_process = modes[k]


# --- used by runner.gd --------------------------------------------------------------------------


func _reset() -> void:
	_failures.clear()
	_expected_errors.clear()


func _free_autofree() -> void:
	for object in _autofree:
		if is_instance_valid(object):
			object.free()
	_autofree.clear()


# --- internals ----------------------------------------------------------------------------------


func _fail(detail: String, msg: String) -> void:
	var text := detail if msg.is_empty() else "%s: %s" % [msg, detail]
	_failures.append("%s (%s)" % [text, _caller_location()])


# The innermost frame outside this file: the suite line that called the assertion. get_stack() is
# filled in debug builds, which is every binary that can run `godot --path ... -s` (the export
# templates refuse --path), so the empty case only guards against surprises.
func _caller_location() -> String:
	var own_path := _own_path()
	for frame in get_stack():
		if frame.source != own_path:
			return "%s:%d" % [frame.source, frame.line]
	return "unknown location"


func _own_path() -> String:
	# get_script() is the suite; this file is the last script in its base chain.
	var script: Script = get_script()
	while script.get_base_script() != null:
		script = script.get_base_script()
	return script.resource_path


# == between different Variant types is a script error in Godot 4 (1 == "1"), so compare types
# first; numbers compare across int/float, and String with StringName, as GDScript does.
func _equal(a, b) -> bool:
	var ta := typeof(a)
	var tb := typeof(b)
	if ta == tb:
		return a == b
	if (ta == TYPE_INT or ta == TYPE_FLOAT) and (tb == TYPE_INT or tb == TYPE_FLOAT):
		return a == b
	if (
		(ta == TYPE_STRING or ta == TYPE_STRING_NAME)
		and (tb == TYPE_STRING or tb == TYPE_STRING_NAME)
	):
		return String(a) == String(b)
	return false


# The components of a number-like value as floats, or null when it has none.
func _components(value):
	if typeof(value) == TYPE_INT or typeof(value) == TYPE_FLOAT:
		return [float(value)]
	var size: int = _VECTOR_SIZES.get(typeof(value), -1)
	if size == -1 and (value is Array or _is_packed_array(value)):
		size = value.size()
	var out := []
	for i in size:
		if typeof(value[i]) != TYPE_INT and typeof(value[i]) != TYPE_FLOAT:
			return null
		out.append(float(value[i]))
	return out if size >= 0 else null


func _is_packed_array(value) -> bool:
	return typeof(value) >= TYPE_PACKED_BYTE_ARRAY and typeof(value) <= TYPE_PACKED_VECTOR4_ARRAY


# Floats at full precision (str() rounds 0.30000000000000004 to 0.3), strings quoted and escaped.
func _repr(value) -> String:
	match typeof(value):
		TYPE_FLOAT:
			return var_to_str(value)
		TYPE_STRING, TYPE_STRING_NAME:
			return '"%s"' % String(value).c_escape()
	return str(value)
