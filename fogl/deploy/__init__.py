"""FOGL across machines, on Flower's deployment engine: a SuperLink on the server, one SuperNode
per robot. :mod:`.client_app` is the robot, :mod:`.server_app` the server, :mod:`.codec` the
messages between them, :mod:`.folders` the data folders each side reads. The Flower app itself
(the components and the run config's defaults) is ``deploy/pyproject.toml``."""
