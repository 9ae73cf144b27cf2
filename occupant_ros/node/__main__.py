"""`python -m occupant_ros.node`: the same as the `occupant_node` executable."""

from . import main

main()
