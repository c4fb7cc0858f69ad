extends "../godot_runner/test_case.gd"
## Every test passes: the supervisor must exit 0 with "3 passed, 0 failed".


func test_arithmetic():
	assert_eq(1 + 1, 2)


func test_coroutine():
	await wait_frames(2)
	assert_true(true)


func test_expected_engine_error():
	expect_engine_error("expected in fixture_passing")
	push_error("expected in fixture_passing")
