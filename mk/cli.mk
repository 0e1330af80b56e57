# mk/cli.mk -- the `gcut` command-line tool (frontends/cli, C++17, OpenCV, Eigen,
# zlib), its tests and the demo.  Included by the top-level Makefile.

CLI_SRC := $(sort $(wildcard frontends/cli/*.cpp))
CLI_OBJ := $(CLI_SRC:frontends/cli/%.cpp=$(BUILD)/obj/cli/%.o)
CLI_BIN := $(BUILD)/bin/gcut
CLI_CXXFLAGS := -std=c++17 $(WARN) $(OPTFLAGS) -Ilibgc/include -isystem /usr/include/opencv4 \
                -isystem /usr/include/eigen3 $(DEFS) $(EXTRA_CXXFLAGS)
# Objects are rebuilt when these flags change (the stamp's content).
CLI_STAMP := $(BUILD)/obj/cli/.flags
$(shell mkdir -p $(BUILD)/obj/cli; echo '$(CLI_CXXFLAGS)' | cmp -s - $(CLI_STAMP) || echo '$(CLI_CXXFLAGS)' > $(CLI_STAMP))
CLI_LIBS := -lopencv_imgcodecs -lopencv_imgproc -lopencv_core -lz

ALL_TARGETS += $(CLI_BIN)

$(BUILD)/obj/cli/%.o: frontends/cli/%.cpp $(CORE_HDR) $(CLI_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(CLI_CXXFLAGS) -MMD -MP -c $< -o $@

-include $(CLI_OBJ:.o=.d)

$(CLI_BIN): $(CLI_OBJ) $(LIB_A)
	@mkdir -p $(@D)
	$(CXX) -o $@ $(CLI_OBJ) $(LIB_A) $(OPT_LIBS) $(CLI_LIBS) -lpthread -lm

TEST_TARGETS += test-cli

.PHONY: test-cli demo-run
test-cli: $(CLI_BIN)
	@$(PYTHON) -m pytest -q -p no:cacheprovider tests/cli

# The main job on the bundled data: Tsukuba stereo with the BVZ spec, its
# disparity map under build/demo/, and its error against the bundled truth.
DEMO_DIR := $(BUILD)/demo
demo-run: $(CLI_BIN)
	@mkdir -p $(DEMO_DIR)
	@echo "gcut demo: Tsukuba stereo, energies/stereo-potts.gce on data/tsukuba (see data/NOTICE)"
	$(CLI_BIN) run energies/stereo-potts.gce left=data/tsukuba/imL.png right=data/tsukuba/imR.png \
	    -o $(DEMO_DIR)/tsukuba_disp.png --vis $(DEMO_DIR)/tsukuba_disp_vis.png
	@echo "wrote $(DEMO_DIR)/tsukuba_disp.png (gray = disparity x 16) and $(DEMO_DIR)/tsukuba_disp_vis.png"
	@printf 'error vs data/tsukuba/groundtruth.png, %% of nonocc pixels with |d - d_true| > 1: '
	@$(CLI_BIN) compare $(DEMO_DIR)/tsukuba_disp.png data/tsukuba/groundtruth.png \
	    --mask data/tsukuba/nonocc.png --est-scale 16 --truth-scale 16

# ---- camera-set parser fuzz target (tests/fuzz/fuzz_cameras.cpp) -------------------
# Replay of its corpus in `make test`; under ASan+UBSan in `make check-sanitize`;
# `make fuzz-cameras [FUZZ_SECONDS=60]` fuzzes it with libFuzzer (clang).
FUZZ_CAM_SRC := tests/fuzz/fuzz_cameras.cpp frontends/cli/cameras.cpp frontends/cli/cli_util.cpp
FUZZ_CAM_FLAGS := -std=c++17 $(WARN) -g -Ifrontends/cli -Ilibgc/include -isystem /usr/include/eigen3

$(BUILD)/tests/fuzz_cameras_replay: $(FUZZ_CAM_SRC) tests/fuzz/regression_driver.c frontends/cli/cameras.hpp
	@mkdir -p $(@D)
	$(CC) -O1 -g -c tests/fuzz/regression_driver.c -o $@.driver.o
	$(CXX) $(FUZZ_CAM_FLAGS) -O1 -o $@ $(FUZZ_CAM_SRC) $@.driver.o

$(BUILD)/tests/fuzz_cameras_replay_san: $(FUZZ_CAM_SRC) tests/fuzz/regression_driver.c frontends/cli/cameras.hpp
	@mkdir -p $(@D)
	$(CC) -O1 -g -fsanitize=address,undefined -c tests/fuzz/regression_driver.c -o $@.driver.o
	$(CXX) $(FUZZ_CAM_FLAGS) -O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined \
	    -o $@ $(FUZZ_CAM_SRC) $@.driver.o

.PHONY: fuzz-cameras-replay sanitize-cameras fuzz-cameras
fuzz-cameras-replay: $(BUILD)/tests/fuzz_cameras_replay
	@$< tests/fuzz/corpus/fuzz_cameras >/dev/null && echo "fuzz-cameras-replay: corpus OK"
sanitize-cameras: $(BUILD)/tests/fuzz_cameras_replay_san
	@$< tests/fuzz/corpus/fuzz_cameras >/dev/null && echo "sanitize-cameras: corpus OK under ASan+UBSan"
TEST_TARGETS += fuzz-cameras-replay
SANITIZE_TARGETS += sanitize-cameras

FUZZ_SECONDS ?= 60
fuzz-cameras:
	@mkdir -p $(BUILD)/fuzz/fuzz_cameras/corpus
	clang++ $(FUZZ_CAM_FLAGS) -O1 -fsanitize=fuzzer,address,undefined -o $(BUILD)/fuzz/fuzz_cameras/fuzz_cameras $(FUZZ_CAM_SRC)
	cp -r tests/fuzz/corpus/fuzz_cameras/. $(BUILD)/fuzz/fuzz_cameras/corpus/
	$(BUILD)/fuzz/fuzz_cameras/fuzz_cameras -max_total_time=$(FUZZ_SECONDS) -max_len=8192 $(BUILD)/fuzz/fuzz_cameras/corpus

# ---- NIfTI reader fuzz target (tests/fuzz/fuzz_nifti.cpp) ---------------------------
FUZZ_NII_SRC := tests/fuzz/fuzz_nifti.cpp frontends/cli/nifti.cpp frontends/cli/cli_util.cpp
$(BUILD)/tests/fuzz_nifti_replay: $(FUZZ_NII_SRC) tests/fuzz/regression_driver.c frontends/cli/image_io.hpp
	@mkdir -p $(@D)
	$(CC) -O1 -g -c tests/fuzz/regression_driver.c -o $@.driver.o
	$(CXX) $(FUZZ_CAM_FLAGS) -O1 -o $@ $(FUZZ_NII_SRC) $@.driver.o -lz
$(BUILD)/tests/fuzz_nifti_replay_san: $(FUZZ_NII_SRC) tests/fuzz/regression_driver.c frontends/cli/image_io.hpp
	@mkdir -p $(@D)
	$(CC) -O1 -g -fsanitize=address,undefined -c tests/fuzz/regression_driver.c -o $@.driver.o
	$(CXX) $(FUZZ_CAM_FLAGS) -O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined \
	    -o $@ $(FUZZ_NII_SRC) $@.driver.o -lz

.PHONY: fuzz-nifti-replay sanitize-nifti fuzz-nifti
fuzz-nifti-replay: $(BUILD)/tests/fuzz_nifti_replay
	@$< tests/fuzz/corpus/fuzz_nifti >/dev/null && echo "fuzz-nifti-replay: corpus OK"
sanitize-nifti: $(BUILD)/tests/fuzz_nifti_replay_san
	@$< tests/fuzz/corpus/fuzz_nifti >/dev/null && echo "sanitize-nifti: corpus OK under ASan+UBSan"
TEST_TARGETS += fuzz-nifti-replay
SANITIZE_TARGETS += sanitize-nifti

fuzz-nifti:
	@mkdir -p $(BUILD)/fuzz/fuzz_nifti/corpus
	clang++ $(FUZZ_CAM_FLAGS) -O1 -fsanitize=fuzzer,address,undefined -o $(BUILD)/fuzz/fuzz_nifti/fuzz_nifti $(FUZZ_NII_SRC) -lz
	cp -r tests/fuzz/corpus/fuzz_nifti/. $(BUILD)/fuzz/fuzz_nifti/corpus/
	$(BUILD)/fuzz/fuzz_nifti/fuzz_nifti -max_total_time=$(FUZZ_SECONDS) -max_len=65536 -rss_limit_mb=2048 $(BUILD)/fuzz/fuzz_nifti/corpus

# ---- the CLI itself under ASan+UBSan (make check-sanitize) ---------------------------
# A sanitized build of gcut (libgcut linked as built) runs the I/O, camera, error
# and small max-flow tests; leaks are errors.
CLI_SAN_BIN := $(BUILD)/san/bin/gcut
CLI_SAN_OBJ := $(CLI_SRC:frontends/cli/%.cpp=$(BUILD)/san/obj/cli/%.o)
$(BUILD)/san/obj/cli/%.o: frontends/cli/%.cpp $(CORE_HDR) $(CLI_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(filter-out -O3,$(CLI_CXXFLAGS)) -O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined \
	    -fno-omit-frame-pointer -MMD -MP -c $< -o $@
-include $(CLI_SAN_OBJ:.o=.d)
$(CLI_SAN_BIN): $(CLI_SAN_OBJ) $(LIB_A)
	@mkdir -p $(@D)
	$(CXX) -fsanitize=address,undefined -o $@ $(CLI_SAN_OBJ) $(LIB_A) $(OPT_LIBS) $(CLI_LIBS) -lpthread -lm
.PHONY: sanitize-cli
sanitize-cli: $(CLI_SAN_BIN)
	@GCUT=$(abspath $(CLI_SAN_BIN)) ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1 \
	    $(PYTHON) -m pytest -q -p no:cacheprovider tests/cli/test_image_io.py tests/cli/test_cameras.py \
	    tests/cli/test_maxflow.py tests/cli/test_roy.py tests/cli/test_run.py -k "not random_flow" && echo "sanitize-cli: passed"
SANITIZE_TARGETS += sanitize-cli
