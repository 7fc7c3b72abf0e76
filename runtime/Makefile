# The reactc runtime: libreactc_rt.a (C99 core + replay) and libreactc_sim.a (C++17 + Eigen).
#   make -C runtime [BUILD=dir] [EIGEN_INC=dir] [SAN=1]
# Sources are read from this directory only; everything written goes to $(BUILD), so an
# installed read-only copy builds fine with BUILD pointing elsewhere.
# Controllers link as: cc main.o ctl.o -L$(BUILD) -lreactc_rt [-lreactc_sim -lstdc++] -lm
# (the sim writes its report with rt_report.o, which rt_main.o already pulls in; a program
# without rt_main lists -lreactc_rt after -lreactc_sim). With MuJoCo, -lreactc_mujoco comes
# before -lreactc_rt, followed by the wheel's libmujoco.so.* and -Wl,-rpath to its directory.

HERE := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
include $(HERE)/strict.mk

ifeq ($(SAN),1)
BUILD ?= build-san
# -O1 (after the -O2 below, so it wins): the sanitizers catch the same faults, and the
# sim's world.cpp, which takes 25 s under ASan/UBSan at -O2, builds in a fraction of that.
# float-cast-overflow: a double out of an integer's range converted to it (not in -fsanitize=undefined).
SANFLAGS := -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -g -O1
else
BUILD ?= build
SANFLAGS :=
endif

# Absolute, so that the dependency files name their objects the same however BUILD was given
# (relative, absolute): otherwise a header change would not rebuild what includes it.
override BUILD := $(abspath $(BUILD))

CC ?= cc
CXX ?= g++
AR ?= ar
EIGEN_INC ?=
PYTHON ?= $(firstword $(wildcard $(HERE)/../.venv/bin/python) python3)
# Not given: ask reactc.resources.eigen_include(), the one place that knows where Eigen is
# (run from the checkout, so it is importable there even without the .venv); without a
# python that can import reactc, a system Eigen. `override`: an empty EIGEN_INC= on the
# command line (as examples/conveyor passes it on) means "not given" too.
ifeq ($(strip $(EIGEN_INC)),)
override EIGEN_INC := $(shell cd $(HERE)/.. && $(PYTHON) -m reactc.resources eigen 2>/dev/null)
endif
ifeq ($(strip $(EIGEN_INC)),)
override EIGEN_INC := $(firstword $(wildcard /usr/include/eigen3 /usr/local/include/eigen3))
endif

MUJOCO_INC ?=
# Not given: the reactc[mujoco] extra's headers (`python -m reactc.resources mujoco`, whose
# first line is the include dir), else none, and the MuJoCo backend is not built.
ifeq ($(strip $(MUJOCO_INC)),)
override MUJOCO_INC := $(firstword $(shell cd $(HERE)/.. && $(PYTHON) -m reactc.resources mujoco 2>/dev/null))
endif

CFLAGS_RT := $(RC_STRICT_CFLAGS) -O2 $(SANFLAGS) -I$(HERE)/include
# The sim at -O3: gcc then inlines Eigen's Transform * Vector3d and the plane geometry, which
# -O2 leaves as calls (a quarter of a grasp period). No fast-math, contraction off: the same
# IEEE operations in the same order, so traces and outcomes are bit for bit those of -O2.
CXXFLAGS_SIM := $(RC_STRICT_CXXFLAGS) -O3 $(SANFLAGS) \
                $(if $(EIGEN_INC),-isystem $(EIGEN_INC)) -I$(HERE)/include
CXXFLAGS_MUJOCO := $(RC_STRICT_CXXFLAGS) -O2 $(SANFLAGS) -isystem $(MUJOCO_INC) -I$(HERE)/include
DEPFLAGS = -MMD -MP -MF $(@:.o=.d)

RT_SRC := $(sort $(wildcard $(HERE)/src/*.c $(HERE)/replay/*.c))
SIM_SRC := $(sort $(wildcard $(HERE)/sim/*.cpp))
RT_OBJ := $(patsubst $(HERE)/%.c,$(BUILD)/%.o,$(RT_SRC))
SIM_OBJ := $(patsubst $(HERE)/%.cpp,$(BUILD)/%.o,$(SIM_SRC))
MUJOCO_SRC := $(sort $(wildcard $(HERE)/mujoco/*.cpp))
MUJOCO_OBJ := $(patsubst $(HERE)/%.cpp,$(BUILD)/%.o,$(MUJOCO_SRC))
# The world layer both worlds share (world/: the TOML reader, the --settings writer, the
# seeded draws). Its objects go into both archives, so that either links alone; linked
# together, the first archive's copy satisfies the second's references and no member is
# taken twice.
WORLD_SRC := $(sort $(wildcard $(HERE)/world/*.cpp))
WORLD_OBJ := $(patsubst $(HERE)/%.cpp,$(BUILD)/%.o,$(WORLD_SRC))

.PHONY: all rt sim mujoco clean
.DELETE_ON_ERROR:

# Without Eigen (EIGEN_INC empty) the C runtime must still build: the sim is attempted and a
# failure is only a warning, so replay-only controllers and their tests keep working.
ifeq ($(strip $(EIGEN_INC))$(if $(SIM_SRC),,none),)
all: rt
	@$(MAKE) --no-print-directory sim || echo "warning: libreactc_sim.a not built:" \
	  "EIGEN_INC is empty (install cmeel-eigen or a system Eigen)" >&2
else
all: rt sim
endif
rt: $(BUILD)/libreactc_rt.a
sim: $(BUILD)/libreactc_sim.a
mujoco: $(BUILD)/libreactc_mujoco.a

# The MuJoCo backend only where its headers are (the reactc[mujoco] extra); without them a
# controller is built without it and says so when --backend mujoco is asked.
ifneq ($(strip $(MUJOCO_INC)),)
all: mujoco
endif

# `ar rcs` of no objects is a valid empty archive, so -lreactc_sim links before sim/ exists.
# The archive is rebuilt from scratch so that a deleted source leaves no stale member.
$(BUILD)/libreactc_rt.a: $(RT_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

$(BUILD)/libreactc_sim.a: $(SIM_OBJ) $(WORLD_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

$(BUILD)/libreactc_mujoco.a: $(MUJOCO_OBJ) $(WORLD_OBJ)
	@mkdir -p $(@D)
	rm -f $@ && $(AR) rcs $@ $^

# Every object depends on the flags too: a changed Makefile or strict.mk rebuilds them all.
FLAGS_FILES := $(HERE)/Makefile $(HERE)/strict.mk

$(BUILD)/mujoco/%.o: $(HERE)/mujoco/%.cpp $(FLAGS_FILES)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS_MUJOCO) $(DEPFLAGS) -c $< -o $@

$(BUILD)/%.o: $(HERE)/%.c $(FLAGS_FILES)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_RT) $(DEPFLAGS) -c $< -o $@

$(BUILD)/%.o: $(HERE)/%.cpp $(FLAGS_FILES)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS_SIM) $(DEPFLAGS) -c $< -o $@

clean:
	rm -rf $(BUILD)

-include $(RT_OBJ:.o=.d) $(SIM_OBJ:.o=.d) $(MUJOCO_OBJ:.o=.d) $(WORLD_OBJ:.o=.d)
