#!/bin/sh
# Starts a background process (its pid into $1), then hangs without answering: killing the
# external method's process group must end both.
sleep 600 &
echo $! > "$1"
exec sleep 600
