# The paper's handwritten controller, linked with the runtime, the sim and replay backends.
#   make -C examples/conveyor handwritten [EIGEN_INC=dir] [SAN=1]
# builds build/handwritten (SAN=1: build/san/handwritten, against runtime/build-san).

RUNTIME := ../../runtime
include $(RUNTIME)/strict.mk
CC ?= cc

# Eigen: given, else found by the runtime's Makefile (`python -m reactc.resources eigen`,
# else a system Eigen): one finder for both.
EIGEN_INC ?=

ifeq ($(SAN),1)
OUT := build/san
RT_BUILD := $(RUNTIME)/build-san
SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -g
else
OUT := build
RT_BUILD := $(RUNTIME)/build
SANFLAGS :=
endif

CFLAGS := $(RC_STRICT_CFLAGS) -O2 $(SANFLAGS) -I$(RUNTIME)/include
LDLIBS := -L$(RT_BUILD) -lreactc_rt -lreactc_sim -lstdc++ -lm

.PHONY: handwritten runtime clean

handwritten: runtime
	@$(MAKE) --no-print-directory $(OUT)/handwritten

runtime:
	$(MAKE) -C $(RUNTIME) EIGEN_INC="$(EIGEN_INC)" SAN=$(SAN)

$(OUT)/handwritten: handwritten.c $(RT_BUILD)/libreactc_rt.a $(RT_BUILD)/libreactc_sim.a
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) handwritten.c -o $@ $(LDLIBS)

clean:
	rm -rf build
