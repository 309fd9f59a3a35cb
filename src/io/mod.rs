//! Import and export of masks (.npy, PNG 8/16-bit, OpenEXR) with a JSON sidecar; atomic writes.
