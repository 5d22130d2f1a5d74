# Every target runs through capillary_law/yade-env, which sets up YADE 2025.2.0
# (host or Debian 13 root) and builds the plugin when needed.
YADE_ENV := capillary_law/yade-env
PYTEST_ARGS ?=

.PHONY: test demo setup clean

test:
	$(YADE_ENV) python3 -m pytest -q tests $(PYTEST_ARGS)

demo:
	$(YADE_ENV) python3 -m yade_scripts.demo_pair

setup:
	$(YADE_ENV) --setup

clean:
	rm -rf capillary_law/build
