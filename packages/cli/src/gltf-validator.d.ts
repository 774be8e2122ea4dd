declare module 'gltf-validator' {
  export interface ValidatorMessage {
    code: string;
    message: string;
    severity: number;
    pointer?: string;
  }
  export interface ValidatorReport {
    issues: { numErrors: number; numWarnings: number; numInfos: number; numHints: number; messages: ValidatorMessage[] };
    info?: Record<string, unknown>;
  }
  export function validateBytes(data: Uint8Array, options?: { maxIssues?: number; externalResourceFunction?: (uri: string) => Promise<Uint8Array> }): Promise<ValidatorReport>;
  /** A .gltf's JSON text; `uri` names it in messages, external resources come from the function. */
  export function validateString(json: string, options?: { maxIssues?: number; uri?: string; externalResourceFunction?: (uri: string) => Promise<Uint8Array> }): Promise<ValidatorReport>;
  export function version(): string;
}
