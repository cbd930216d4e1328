// @brief Vite build of the gears viewer into dist/: relative asset paths, so `gears view`
// (or any static server) can serve it from any folder.
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    chunkSizeWarningLimit: 1024, // three.js alone is ~600 kB minified
  },
});
