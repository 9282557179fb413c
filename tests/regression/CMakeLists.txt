# The regression driver of opt's ipm (opt_regression.cpp): 1856 seeded instances and 297 scene
# samples (scene_problems.txt), cold and warm, checked against the stored baseline. It takes about a second and runs in the Release stage of the
# suite; `ctest -L regression` runs it alone. After an intended change of the solver's answers,
# regenerate the baseline with
# `opt_regression --scenes tests/regression/scene_problems.txt --write tests/regression/opt_ipm_baseline.txt`.
add_executable(opt_regression opt_regression.cpp)
target_link_libraries(opt_regression PRIVATE wb_test_support wb_method_optimization)
# The baseline is recorded with the kernels a Release build dispatches to (x86-64-v3/v4, FMA).
# The sanitizer build uses the baseline x86-64 kernels (WB_LANES_BASELINE_ONLY), which round
# differently, and some cooperative_arms g3 samples sit at the solver's rounding floor: there two
# of them fail and the g3 warm iterations rise by 30 %, so the comparison is made in Release only.
if(NOT WB_SANITIZE)
  add_test(NAME opt_ipm_regression
           COMMAND opt_regression --scenes ${CMAKE_CURRENT_SOURCE_DIR}/scene_problems.txt
                   --baseline ${CMAKE_CURRENT_SOURCE_DIR}/opt_ipm_baseline.txt)
  set_tests_properties(opt_ipm_regression PROPERTIES LABELS regression TIMEOUT ${WB_TEST_TIMEOUT_S})
endif()
# Writes samples of a built-in scene as the problem lines of scene_problems.txt.
add_executable(opt_scene_export opt_scene_export.cpp)
target_link_libraries(opt_scene_export PRIVATE wb_scenes)
# Digests of every built-in scene's samples (scene_digest.cpp): a change to a scene that is
# meant to keep its behaviour must keep every digest. It takes about a second. The baseline is
# recorded by a Release build; other optimisation levels and the sanitizer build may contract or
# reorder floating-point operations differently (Bullet and Eigen are compiled into the scenes),
# so the comparison is made in Release only. After an intended change of a scene's samples,
# regenerate with `scene_digest --write tests/regression/scene_digests.txt`.
add_executable(scene_digest scene_digest.cpp)
target_link_libraries(scene_digest PRIVATE wb_scenes)
if(NOT WB_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME scene_digest_regression
           COMMAND scene_digest --baseline ${CMAKE_CURRENT_SOURCE_DIR}/scene_digests.txt)
  set_tests_properties(scene_digest_regression PROPERTIES LABELS regression
                       TIMEOUT ${WB_TEST_TIMEOUT_S})
endif()

# opt's ipm over every sample of an exported scene (cold, and warm along the series).
add_executable(opt_scene_sweep opt_scene_sweep.cpp)
target_link_libraries(opt_scene_sweep PRIVATE wb_method_optimization)
# The warm start along real series: every sample of a scene, warm-started from the previous
# one as `bench run` does (opt_scene_sweep fails on a failed solve or on a warm mean or maximum
# above the bounds, which leave room for other CPUs' rounding, which moves single counts).
# Release only, like opt_ipm_regression (the sanitizer build's baseline kernels round
# differently); about 1–3 s each.
function(wb_warm_series_test name label mean max)
  string(REPLACE ";" " " scene_args "${ARGN}")
  add_test(NAME ${name}
           COMMAND sh -c "'$<TARGET_FILE:opt_scene_export>' ${scene_args} --every 1 \
--label ${label} > ${label}_series.txt && '$<TARGET_FILE:opt_scene_sweep>' ${label}_series.txt \
--expect-warm-mean ${mean} --expect-warm-max ${max}"
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS regression TIMEOUT ${WB_TEST_TIMEOUT_S})
endfunction()
if(NOT WB_SANITIZE)
  # cooperative_arms g3: four arms pushing nearly the same force, ball multipliers of 1e4–1e6.
  # Before the warm runs with large multipliers refined, probed their first step and stepped
  # cautiously (SocpIpmSettings::warm_refine_multiplier, warm_probe_step) they took 18.5
  # iterations on average (max 26); now about 10.5 (max 17).
  wb_warm_series_test(opt_warm_series_arms_g3 arms_g3 12 24 cooperative_arms --set scenario=g3)
  # cooperative_arms g1 and ur5_plate K_v1 g3: forces nearly perpendicular to the lever arms,
  # so each effector's balls (19) and (20) nearly coincide; today 13.2 (max 19) and 11.7
  # (max 21) warm iterations.
  wb_warm_series_test(opt_warm_series_arms_g1 arms_g1 14 21 cooperative_arms --set scenario=g1)
  wb_warm_series_test(opt_warm_series_ur5_kv1_g3 ur5_kv1_g3 12.5 28
                      ur5_plate --set kv_scale_per_s=7.0 --set scenario=g3)
endif()
