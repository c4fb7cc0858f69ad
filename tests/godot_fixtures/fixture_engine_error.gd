extends "../godot_runner/test_case.gd"
## Engine errors inside tests: unexpected ones fail the test, declared ones do not.


func test_unexpected_push_error():
	push_error("unexpected fixture error")


func test_unexpected_cpp_error():
	get_node("no_such_child")  # ERR_FAIL in C++: "Node not found"


func test_script_runtime_error():
	var missing = null
	missing.call("anything")


func test_expected_error():
	expect_engine_error("expected fixture error")
	push_error("expected fixture error")


func test_expected_error_missing():
	expect_engine_error("never raised")
