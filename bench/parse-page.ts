/** The parse race in a Chromium page (bench/parse.ts bundles this file and injects it). */
import { firstTouchUsPerPage, measureParse, type Measured } from './parse-measure.ts';

declare const globalThis: { ayatsuriParseBench?: () => Measured & { pageUs: number } };

globalThis.ayatsuriParseBench = () => ({ ...measureParse(false), pageUs: firstTouchUsPerPage() });
