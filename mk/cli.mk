# mk/cli.mk -- the `gcut` command-line tool (frontends/cli, C++17, OpenCV, Eigen,
# zlib), its tests and the demo.  Included by the top-level Makefile.

CLI_SRC := $(sort $(wildcard frontends/cli/*.cpp))
CLI_OBJ := $(CLI_SRC:frontends/cli/%.cpp=$(BUILD)/obj/cli/%.o)
CLI_BIN := $(BUILD)/bin/gcut
CLI_CXXFLAGS := -std=c++17 $(WARN) $(OPTFLAGS) -Ilibgc/include -isystem /usr/include/opencv4 \
                -isystem /usr/include/eigen3 $(DEFS) $(CLI_FEATURES) $(EXTRA_CXXFLAGS)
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
