# The example against an installed fragsed, found with pkg-config:
#   make PKG_CONFIG_PATH=PREFIX/lib/pkgconfig    (not needed for /usr or /usr/local)
#   ./example run1
# The run path (-rpath) lets the program find libfragsed.so in PREFIX/lib.
PKG_CONFIG ?= pkg-config
CFLAGS ?= -O2 -Wall -Wextra -Werror
CFLAGS += $(shell $(PKG_CONFIG) --cflags fragsed)
LDFLAGS += -Wl,-rpath,$(shell $(PKG_CONFIG) --variable=libdir fragsed)
LDLIBS += $(shell $(PKG_CONFIG) --libs fragsed) -lm

example: example.c

clean:
	rm -f example

.PHONY: clean
