# The example against an installed fragsed, found with pkg-config:
#   make PKG_CONFIG_PATH=PREFIX/lib/pkgconfig    (not needed for /usr or /usr/local)
#   ./example run1
# The run path (-rpath) lets the program find libfragsed.so in PREFIX/lib.
PKG_CONFIG ?= pkg-config
# $(shell) sees the environment only, not a PKG_CONFIG_PATH given on make's
# command line: pass it on.
PC = $(if $(PKG_CONFIG_PATH),PKG_CONFIG_PATH='$(PKG_CONFIG_PATH)') $(PKG_CONFIG)
CFLAGS ?= -O2 -Wall -Wextra -Werror
CFLAGS += $(shell $(PC) --cflags fragsed)
LDFLAGS += -Wl,-rpath,$(shell $(PC) --variable=libdir fragsed)
LDLIBS += $(shell $(PC) --libs fragsed) -lm

example: example.c

clean:
	rm -f example

.PHONY: clean
