extends "../godot_runner/test_case.gd"
## Tests of the assertion helpers themselves. An assertion that should fail runs inside
## _failures_of(), which takes the failures it records back out of the test.

var _hook_calls: Array[String] = []
var _node_of_previous_test: Node


func before_all():
	_hook_calls.append("before_all")


func before_each():
	_hook_calls.append("before_each")


## Runs `check` and returns the failures it recorded, removing them from the current test.
func _failures_of(check: Callable) -> Array[String]:
	var before := _failures.size()
	check.call()
	var added: Array[String] = _failures.slice(before)
	_failures.resize(before)
	return added


func _fails(check: Callable) -> bool:
	return _failures_of(check).size() == 1


func test_hooks_run_once_per_suite_and_once_per_test():
	# This is the first test in source order.
	assert_eq(_hook_calls, ["before_all", "before_each"])


func test_assert_eq():
	assert_eq(2, 2)
	assert_eq(1, 1.0, "int and float compare by value")
	assert_eq(&"name", "name", "StringName and String compare as text")
	assert_eq([1, [2, "x"]], [1, [2, "x"]])
	assert_eq({"a": Vector3(1, 2, 3)}, {"a": Vector3(1, 2, 3)})
	assert_true(_fails(func(): assert_eq(1, 2)))
	# == between unrelated types is a script error in Godot 4; the assertion must just fail.
	assert_true(_fails(func(): assert_eq(1, "1")))
	assert_true(_fails(func(): assert_eq(null, 0)))
	assert_true(_fails(func(): assert_eq(Node, 1)))


func test_assert_ne():
	assert_ne(1, 2)
	assert_ne(1, "1")
	assert_true(_fails(func(): assert_ne(3, 3)))


func test_failure_message_names_expected_got_message_file_and_line():
	var line: int = get_stack()[0].line + 1
	var failures := _failures_of(func(): assert_eq(0.1 + 0.2, 0.3, "float sum"))
	assert_eq(failures.size(), 1)
	var expected := (
		"float sum: expected 0.3, got 0.30000000000000004 (%s:%d)"
		% [get_script().resource_path, line]
	)
	assert_eq(failures[0], expected)


func test_assert_almost_eq_floats():
	assert_almost_eq(0.1 + 0.2, 0.3, 1e-9)
	assert_almost_eq(1.0, 1.25, 0.25, "the tolerance is inclusive")
	assert_almost_eq(-1.0, -1.25, 0.25)
	assert_almost_eq(3, 3.0, 0.0, "ints count as numbers")
	assert_true(_fails(func(): assert_almost_eq(1.0, 1.2501, 0.25)))
	assert_true(_fails(func(): assert_almost_eq(NAN, NAN, 1.0)), "NaN is never close")
	assert_true(_fails(func(): assert_almost_eq(INF, INF, 1.0)), "inf - inf is NaN")


func test_assert_almost_eq_vectors_and_quaternions():
	assert_almost_eq(Vector3(1, 2, 3), Vector3(1.05, 1.95, 3), 0.1)
	assert_almost_eq(Vector2(1, 2), Vector2(1.5, 2), Vector2(0.5, 0.0), "a tolerance per component")
	var q := Quaternion(Vector3.UP, 0.5)
	assert_almost_eq(q, Quaternion(Vector3.UP, 0.5 + 1e-6), 1e-5)
	assert_almost_eq(Color(0.5, 0.5, 0.5), Color(0.5, 0.5, 0.51), 0.02)
	assert_almost_eq(PackedFloat32Array([1, 2]), [1.0, 2.0], 0.0)
	assert_true(_fails(func(): assert_almost_eq(Vector3(1, 2, 3), Vector3(1, 2, 3.2), 0.1)))
	assert_true(_fails(func(): assert_almost_eq(q, -q, 0.1)), "component-wise: q and -q differ")
	assert_true(_fails(func(): assert_almost_eq(Vector3.ONE, Vector2.ONE, 1.0)), "sizes differ")
	assert_true(_fails(func(): assert_almost_eq("1", "1", 1.0)), "strings have no components")


func test_assert_true_and_false_want_booleans():
	assert_true(true)
	assert_false(false)
	assert_true(_fails(func(): assert_true(false)))
	assert_true(_fails(func(): assert_true(1)), "1 is not true")
	assert_true(_fails(func(): assert_false(null)), "null is not false")


func test_assert_null_and_not_null():
	assert_null(null)
	assert_not_null(0)
	assert_not_null(Vector3.ZERO)
	assert_true(_fails(func(): assert_null(0)))
	assert_true(_fails(func(): assert_not_null(null)))


func test_assert_has():
	assert_has([1, 2, 3], 2)
	assert_has({"key": 1}, "key")
	assert_has("cadenza", "den")
	assert_has(PackedStringArray(["a", "b"]), "b")
	assert_true(_fails(func(): assert_has([1, 2], 3)))
	assert_true(_fails(func(): assert_has({"key": 1}, 1)), "dictionaries are searched by key")
	assert_true(_fails(func(): assert_has(42, 4)), "not a container")


func test_fail_test():
	var failures := _failures_of(func(): fail_test("on purpose"))
	assert_eq(failures.size(), 1)
	assert_true(failures[0].begins_with("on purpose ("))


func test_expected_engine_error_does_not_fail():
	expect_engine_error("Node not found")
	var node := add_child_autofree(Node.new())
	node.get_node("missing")


func test_coroutine_test_waits_for_frames():
	var start := Engine.get_process_frames()
	await wait_frames(3)
	assert_eq(Engine.get_process_frames() - start, 3)


func test_add_child_autofree_puts_node_in_tree():
	_node_of_previous_test = add_child_autofree(Node3D.new())
	assert_true(_node_of_previous_test.is_inside_tree())
	assert_not_null(_node_of_previous_test.get_tree())


func test_autofree_freed_node_of_previous_test():
	assert_false(is_instance_valid(_node_of_previous_test))
