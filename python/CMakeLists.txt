# [scale] Python module (stub; see issue #11).
