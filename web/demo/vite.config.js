import { defineConfig } from 'vite';

export default defineConfig({
  // Relative asset URLs, so that the build works from any folder or sub-path.
  base: './',
  resolve: {
    // shardkit is linked from ../shardkit: use this app's one copy of three.
    dedupe: ['three'],
  },
  // shardkit's wasm loader awaits at its top level; its worker is a module worker.
  // three.js alone is about 580 kB minified.
  build: { target: 'es2022', chunkSizeWarningLimit: 1000 },
  worker: { format: 'es' },
  optimizeDeps: { exclude: ['shardkit'] },
  // The linked package (and its wasm) lives beside this app, outside its root.
  server: { host: '127.0.0.1', fs: { allow: ['.', '../shardkit'] } },
  preview: { host: '127.0.0.1' },
});
