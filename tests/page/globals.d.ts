// What the page adds to `window` for the page tests and the benchmark (www/main.js, www/ngsim.js).
interface Window {
  platoonLab: any;
}
